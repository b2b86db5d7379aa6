#include "models/stage_training.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/dataset.h"
#include "core/git_commit.h"
#include "core/median.h"
#include "core/sha256.h"
#include "core/species_table.h"
#include "core/zoo_dataset.h"
#include "models/bundle.h"
#include "models/compute_threads.h"
#include "models/config_variants.h"
#include "models/distributed.h"
#include "models/model_config.h"
#include "models/stage_init.h"
#include "models/train_resume.h"
#include "models/train_stage_jobs.h"
#include "models/trainer.h"

namespace xmogen {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

bool knownStage(const std::string& stage) {
  const auto& s = trainStages();
  return std::find(s.begin(), s.end(), stage) != s.end();
}

std::string stageList() {
  std::string out;
  for (const std::string& s : trainStages()) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// The built-in config, or its variant (the bundle's config name is then "BASE+VARIANT").
ModelConfig requestConfig(const StageRunOptions& o) {
  const ModelConfig base = builtinModelConfig(o.config);
  return o.variant.empty() ? base : variantConfig(base, o.variant);
}

int stepsOf(const ModelConfig& config, const std::string& stage, int requested) {
  if (requested != 0) return requested;
  const TrainConfig& t = config.train;
  if (stage == "textenc") return t.textenc_steps;
  if (stage == "cgae") return t.cgae_steps;
  if (stage == "ae") return t.ae_steps;
  if (stage == "mcm") return t.mcm_steps;
  return t.gen_steps;
}

// The existing bundle at `dir`, or none when nothing is there. Refuses a folder that is not a
// bundle (it would be replaced) and a bundle of another config.
std::optional<Bundle> existingBundle(const fs::path& dir, const ModelConfig& config) {
  if (!fs::exists(dir)) return std::nullopt;
  if (fs::is_directory(dir) && fs::is_empty(dir)) return std::nullopt;
  if (!fs::exists(dir / "manifest.json"))
    throw std::runtime_error(
        dir.string() + " exists and is not a bundle (no manifest.json): choose another --out");
  Bundle b = Bundle::open(dir);
  if (b.configName() != config.name)
    throw std::runtime_error(
        "bundle " + dir.string() + " was made with config '" + b.configName() + "', not '" +
        config.name + "': use the config (and --variant) it was made with" + " or another --out");
  return b;
}

// The bundle's feature statistics are `stats` (those of `source`: the dataset, or the --init
// bundle when fine-tuning), or it has none yet.
void checkStats(const Bundle& bundle, const FeatureStats& stats, const std::string& source) {
  const json& s = bundle.manifest().at("stats");
  if (s.is_null()) return;
  const FeatureStats a = bundle.stats();
  bool same = a.mean.size() == stats.mean.size() && a.std.size() == stats.std.size();
  for (size_t i = 0; same && i < a.mean.size(); ++i)
    same =
        std::abs(a.mean[i] - stats.mean[i]) <= 1e-5f && std::abs(a.std[i] - stats.std[i]) <= 1e-5f;
  if (!same)
    throw std::runtime_error("bundle " + bundle.dir().string() +
                             " was trained on data with other feature statistics than " + source +
                             ": use the same one or another --out");
}

// What normalises the data of a run: the --init bundle's statistics when fine-tuning (checked
// against the dataset's feature layout), else the dataset's.
FeatureStats runStats(const Dataset& dataset, const Bundle* init) {
  FeatureStats own = dataset.readStats();
  if (!init) return own;
  FeatureStats s = init->stats();
  if (s.mean.size() != own.mean.size())
    throw std::runtime_error("--init " + init->dir().string() + " normalises " +
                             std::to_string(s.mean.size()) + " features, dataset " +
                             dataset.dir().string() + " has " + std::to_string(own.mean.size()));
  return s;
}

std::string statsSource(const StageRunOptions& o) {
  return o.init.empty() ? o.data.string() : "--init " + o.init.string();
}

RunIdentity stageRunIdentity(const StageRunOptions& o, const ModelConfig& config,
                             const Dataset& dataset, const Bundle* init) {
  // Read, not joined: the rank count is known before any rendezvous.
  const char* world = std::getenv("WORLD_SIZE");
  return {{"stage", o.stage},
          {"config", config.name},
          {"config_sha256", sha256Hex(modelConfigJson(config))},
          {"data", dataset.fingerprint()},
          {"seed", std::to_string(o.seed)},
          {"ranks", world && *world ? world : "1"},
          {"init", initIdentity(init, o.stage)}};
}

struct CheckedRequest {
  ModelConfig config;
  Dataset dataset;
  // The bundle the stage reads its upstream parts from: --out as it is, or, for a new --out
  // when fine-tuning, the --init bundle it will start as a copy of.
  std::optional<Bundle> bundle;
  std::optional<Bundle> init;  // --init
  FeatureStats stats;          // what normalises the data (runStats)
  int steps = 0;
  RunIdentity identity;  // what a checkpoint of this run records (models/train_resume.h)
};

CheckedRequest check(const StageRunOptions& o) {
  if (!knownStage(o.stage))
    throw std::invalid_argument("unknown stage '" + o.stage + "' (expected one of " + stageList() +
                                ")");
  if (o.steps < 0)
    throw std::invalid_argument("steps: expected a positive count, got " + std::to_string(o.steps));
  if (o.bundle.empty()) throw std::invalid_argument("no output bundle given");
  ModelConfig config = requestConfig(o);
  checkDataParallelStage(o.stage, config.ae.bottleneck);
  if (o.data.empty()) throw std::invalid_argument("no dataset given");
  if (!fs::is_directory(o.data))
    throw std::runtime_error("dataset " + o.data.string() + ": no such folder");
  Dataset dataset = Dataset::open(o.data);
  std::optional<Bundle> init;
  if (!o.init.empty()) {
    if (!o.variant.empty())
      throw std::invalid_argument("--init fine-tunes the config itself, not a --variant");
    init = openInitBundle(o.init, config, o.stage);
  }
  FeatureStats stats = runStats(dataset, init ? &*init : nullptr);
  std::optional<Bundle> bundle = existingBundle(o.bundle, config);
  if (bundle) checkStats(*bundle, stats, statsSource(o));
  if (!bundle && init) bundle = init;  // a new --out starts as a copy of the init
  for (const std::string& part : stagePrerequisites(o.stage))
    if (!bundle || !bundle->hasPart(part))
      throw std::runtime_error("bundle " + o.bundle.string() + " has no '" + part +
                               "' part, which stage " + o.stage + " needs: run `xmogen train " +
                               part + " --out " + o.bundle.string() + "` first");
  const int steps = stepsOf(config, o.stage, o.steps);
  RunIdentity identity = stageRunIdentity(o, config, dataset, init ? &*init : nullptr);
  if (o.resume) checkResumeCheckpoint(stageRunDir(o.bundle, o.stage), steps, identity);
  return {std::move(config),  std::move(dataset), std::move(bundle),
          std::move(init),    std::move(stats),   steps,
          std::move(identity)};
}

// An exclusive flock on BUNDLE.lock (a file beside the bundle, left in place as lock files are)
// for as long as it lives.
class BundleLock {
 public:
  explicit BundleLock(const fs::path& bundle) {
    const fs::path path = fs::absolute(bundle).lexically_normal().string() + ".lock";
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0 || ::flock(fd_, LOCK_EX) != 0)
      throw std::runtime_error(path.string() + ": cannot lock: " + std::strerror(errno));
  }
  ~BundleLock() {
    if (fd_ >= 0) ::close(fd_);  // closing releases the lock
  }
  BundleLock(const BundleLock&) = delete;
  BundleLock& operator=(const BundleLock&) = delete;

 private:
  int fd_ = -1;
};

// The new bundle: everything of the bundle as it is NOW, this stage's parts replaced, the
// dataset's species table and statistics, and the stage's record. The bundle is read again under
// the lock rather than reused from the start of the run, so stages that need none of each other's
// parts (textenc, cgae and ae; mcm beside the evaluator) can train at once into one bundle: a part
// another process wrote meanwhile is kept, not overwritten with the copy this run started from.
// The process group of this process's data-parallel run, made once (null with one process).
// Never destroyed: a Gloo group torn down by the exit handlers could wait on a rank that has
// already gone; the process's exit closes its sockets.
DistributedContext* processGroup() {
  static DistributedContext* group =
      DistributedContext::fromEnvironment(std::chrono::minutes(30)).release();
  return group;
}

void writeBundle(const StageRunOptions& o, const CheckedRequest& r, const StageJob& job,
                 const json& init_record) {
  BundleLock lock(o.bundle);
  std::optional<Bundle> current = existingBundle(o.bundle, r.config);
  if (current) checkStats(*current, r.stats, statsSource(o));
  // A new --out when fine-tuning: everything of the init, this stage's parts replaced.
  if (!current && r.init) current = r.init;
  BundleWriter w(o.bundle);
  w.setConfig(r.config);
  json stages = json::object();
  if (current) {
    const json& m = current->manifest();
    if (!m.at("vocabulary").is_null()) w.setVocabulary(m.at("vocabulary"));
    static const char* kReserved[] = {"format_version", "created_by", "config", "vocabulary",
                                      "species",        "stats",      "files"};
    for (const auto& [key, value] : m.items()) {
      if (std::find_if(std::begin(kReserved), std::end(kReserved),
                       [&](const char* k) { return key == k; }) != std::end(kReserved))
        continue;
      if (key == "stages")
        stages = value;
      else
        w.setExtra(key, value);
    }
    for (const std::string& part : current->parts()) w.addPart(part, current->tensors(part));
  }
  const json dataset_species = json::parse(readFile(r.dataset.dir() / "species.json"));
  w.setSpecies(r.init ? mergedSpeciesTable(r.init->species(), dataset_species) : dataset_species);
  w.setStats(r.stats);
  job.write(w);
  const std::string commit = gitCommit();
  stages[o.stage] = {{"command_line", o.command_line},
                     {"seed", o.seed},
                     {"steps", r.steps},
                     {"threads", torch::get_num_threads()},  // --resume is exact at the same count
                     {"ranks", dataParallelRank().world},    // and the same number of ranks
                     {"data", fs::absolute(o.data).lexically_normal().string()},
                     {"git_commit", commit.empty() ? json(nullptr) : json(commit)}};
  if (!init_record.is_null()) stages[o.stage]["initialised_from"] = init_record;
  w.setExtra("stages", stages);
  w.setCreatedBy(o.command_line, o.seed, commit);
  w.commit();
}

}  // namespace

DataParallelRank dataParallelRank() {
  const DistributedContext* group = processGroup();
  if (!group) return {};
  return {group->rank(), group->worldSize()};
}

void dataParallelBarrier() {
  if (DistributedContext* group = processGroup()) group->barrier();
}

void requireOneProcess(const std::string& what, const std::string& why) {
  // Read before any rendezvous, so the refusal comes at once on every rank.
  const char* world = std::getenv("WORLD_SIZE");
  if (world && *world && std::string(world) != "1")
    throw std::invalid_argument(what + " trains in one process only (WORLD_SIZE is " + world +
                                "): " + why +
                                "; data parallel is for ae (continuous or fsq), mcm and gen");
}

void checkDataParallelStage(const std::string& stage, const std::string& ae_bottleneck) {
  if (stage == "textenc")
    requireOneProcess("stage textenc", "its InfoNCE takes its negatives from the whole batch");
  else if (stage == "cgae")
    requireOneProcess("stage cgae", "it takes seconds");
  else if (stage == "ae" && (ae_bottleneck == "vq" || ae_bottleneck == "rvq"))
    requireOneProcess("stage ae with ae.bottleneck " + ae_bottleneck,
                      "its codebook is a buffer that each rank would update from its own share");
}

std::vector<std::string> stagePrerequisites(const std::string& stage) {
  if (stage == "mcm") return {"ae"};
  if (stage == "gen") return {"textenc", "ae", "mcm"};
  return {};
}

fs::path stageRunDir(const fs::path& bundle, const std::string& stage) {
  fs::path b = bundle;
  if (!b.has_filename()) b = b.parent_path();  // "out/" -> "out"
  return fs::path(b.string() + ".runs") / stage;
}

void checkStageRequest(const StageRunOptions& options) { check(options); }

void checkResumable(const StageRunOptions& o) {
  const ModelConfig config = requestConfig(o);
  std::optional<Bundle> init;
  if (!o.init.empty()) init = openInitBundle(o.init, config, o.stage);
  checkResumeCheckpoint(
      stageRunDir(o.bundle, o.stage), stepsOf(config, o.stage, o.steps),
      stageRunIdentity(o, config, Dataset::open(o.data), init ? &*init : nullptr));
}

StageRunResult trainStage(const StageRunOptions& o) {
  const CheckedRequest r = check(o);
  setComputeThreads(o.threads > 0 ? o.threads : defaultTrainThreads());
  DistributedContext* group = processGroup();
  const DataParallelRank place = dataParallelRank();
  // Each rank trains on its share of the step's batch; the bundle gets the config as given.
  ModelConfig rank_config = r.config;
  if (place.world > 1) {
    const int batch = r.config.train.batch;
    if (batch % place.world != 0)
      throw std::invalid_argument("config " + r.config.name + ": train.batch " +
                                  std::to_string(batch) + " does not split evenly over " +
                                  std::to_string(place.world) + " ranks (WORLD_SIZE)");
    rank_config.train.batch = batch / place.world;
  }
  StageInputs in;
  in.dataset = &r.dataset;
  in.stats = &r.stats;
  in.config = &rank_config;
  in.seed = o.seed;
  in.steps = r.steps;
  in.bundle = r.bundle ? &*r.bundle : nullptr;
  in.rank = place.rank;
  StageJob job = makeStageJob(o.stage, in);
  // Fine-tuning: the modules start from the init's weights (before the loop copies them into
  // its EMA; a --resume then restores the checkpoint's over them, as without --init).
  const json init_record = r.init ? initialiseFromBundle(*r.init, job.modules) : json();

  StageRunResult result;
  result.stage = o.stage;
  result.steps = r.steps;
  result.run_dir = stageRunDir(o.bundle, o.stage);
  if (r.init) {
    for (const auto& [name, sha] : init_record.at("loaded").items())
      result.initialised.push_back(name);
    for (const auto& [name, why] : init_record.at("fresh").items())
      result.fresh[name] = why.get<std::string>();
  }
  TrainLoopOptions lo =
      TrainLoopOptions::fromConfig(r.config.train, r.steps, result.run_dir, o.resume);
  lo.lr.min_fraction = 0.1;  // the last steps still learn (ae_training.h's schedule)
  lo.identity = r.identity;
  lo.ema_decay = o.stage == "gen" ? r.config.train.ema_decay : 0.0;
  if (job.tune) job.tune(lo);
  lo.distributed = group;
  TrainLoop loop(lo);
  for (const auto& [name, module] : job.modules) loop.addModule(name, module);
  for (const auto& [name, generator] : job.generators) loop.addGenerator(name, generator);
  bool started = false;
  loop.onProgress([&](const TrainProgress& p) {
    if (!started) {
      started = true;
      result.start_step = p.step - 1;
    }
    result.final_losses = p.running_losses;
    if (!o.progress || place.rank != 0) return;  // one progress bar, rank 0's
    StageProgress sp;
    sp.stage = o.stage;
    sp.step = p.step;
    sp.total_steps = p.total_steps;
    sp.start_step = loop.startStep();
    sp.steps_per_s = p.steps_per_s;
    sp.eta_s = p.eta_s;
    sp.losses = formatRunningLosses(p);
    o.progress(sp);
  });
  loop.run(job.step);
  result.start_step = loop.startStep();
  for (const auto& [name, module] : job.modules)
    if (const Ema* ema = loop.ema(name)) ema->copyTo(*module);
  // The ranks hold the same weights (trainer.h); rank 0 writes them, and the others wait for it,
  // so that a next stage on any rank finds this one's part in the bundle.
  if (place.rank == 0) writeBundle(o, r, job, init_record);
  dataParallelBarrier();
  return result;
}

StageBenchResult benchStage(const StageBenchOptions& o) {
  if (!knownStage(o.stage))
    throw std::invalid_argument("unknown stage '" + o.stage + "' (expected one of " + stageList() +
                                ")");
  if (o.warmup_steps < 0 || o.window_steps < 1 || o.windows < 1)
    throw std::invalid_argument(
        "bench train: expected warm-up >= 0, window steps and windows >= 1");
  const ModelConfig config = builtinModelConfig(o.config);
  const std::string tag = std::to_string(static_cast<long>(::getpid()));
  const fs::path scratch = fs::temp_directory_path() / ("xmogen_bench_train_" + tag);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{scratch};
  fs::path data = o.data;
  if (data.empty()) {
    // A small zoo of six clearly different species, like the model tests use.
    ZooDatasetOptions zoo;
    zoo.out = scratch / "zoo";
    zoo.clips = 150;
    zoo.seed = 7;
    zoo.species = {"human_adult_man", "human_child_8y", "domestic_cat",
                   "dog_labrador",    "horse",          "giraffe"};
    zoo.force = true;
    writeZooDataset(zoo, builtinSpecies());
    data = zoo.out;
  }
  const Dataset dataset = Dataset::open(data);
  StageBenchResult result;
  result.threads = o.threads > 0 ? o.threads : defaultTrainThreads();
  setComputeThreads(result.threads);
  const int steps = o.warmup_steps + o.window_steps * o.windows;
  StageInputs in;
  in.dataset = &dataset;
  in.config = &config;
  in.seed = o.seed;
  in.steps = steps;
  in.random_upstream = true;
  StageJob job = makeStageJob(o.stage, in);
  result.batch = job.samples_per_step;

  TrainLoopOptions lo = TrainLoopOptions::fromConfig(config.train, steps, scratch / "run", false);
  lo.ema_decay = o.stage == "gen" ? config.train.ema_decay : 0.0;
  lo.checkpoint_every = 0;  // only the final one, after the last timed window
  lo.log_every = o.window_steps;
  if (job.tune) job.tune(lo);
  TrainLoop loop(lo);
  for (const auto& [name, module] : job.modules) loop.addModule(name, module);
  for (const auto& [name, generator] : job.generators) loop.addGenerator(name, generator);
  using Clock = std::chrono::steady_clock;
  Clock::time_point window_start = Clock::now();
  loop.onProgress([&](const TrainProgress& p) {
    const int timed = p.step - o.warmup_steps;
    if (timed == 0) window_start = Clock::now();
    if (timed <= 0 || timed % o.window_steps != 0) return;
    const auto now = Clock::now();
    const double s = std::chrono::duration<double>(now - window_start).count();
    result.window_rates.push_back(o.window_steps * double(result.batch) / s);
    window_start = now;
  });
  if (o.warmup_steps == 0) window_start = Clock::now();
  loop.run(job.step);
  result.samples_per_s = median(result.window_rates);
  return result;
}

}  // namespace xmogen
