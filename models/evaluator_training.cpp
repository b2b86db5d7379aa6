#include "models/evaluator_training.h"

#include <algorithm>
#include <memory>
#include <random>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "core/git_commit.h"
#include "core/motion_features.h"
#include "models/bundle.h"
#include "models/compute_threads.h"
#include "models/evaluator.h"
#include "models/stage_training.h"
#include "models/train_resume.h"
#include "models/trainer.h"
#include "models/vocabulary.h"

namespace xmogen {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr const char* kPart = "evaluator";

// The train clips as normalised features with their captions, tokenised once.
struct EvaluatorTrainSet {
  FeatureStats stats;
  Vocabulary vocabulary;
  std::vector<torch::Tensor> features;                 // (rows, 76), normalised
  std::vector<std::vector<std::string>> captions;      // at least one per clip
  std::vector<std::vector<std::vector<int64_t>>> ids;  // [clip][caption] word ids
};

EvaluatorTrainSet loadTrainSet(const Dataset& dataset, const EvaluatorConfig& config) {
  std::vector<MotionFeatures> raw;
  EvaluatorTrainSet set;
  std::vector<std::string> all_captions;
  for (const std::string& id : dataset.split("train")) {
    const std::vector<Caption> captions = dataset.readCaptions(id);
    if (captions.empty()) continue;
    const MotionClip clip = dataset.readClip(id);
    if (clip.frames < 2) continue;
    raw.push_back(encodeFeatures(clip));
    // A caption of a time span still describes part of this clip: kept as a (noisier) positive.
    std::vector<std::string> texts;
    for (const Caption& c : captions) texts.push_back(c.text);
    all_captions.insert(all_captions.end(), texts.begin(), texts.end());
    set.captions.push_back(std::move(texts));
  }
  if (raw.size() < 2)
    throw std::runtime_error("dataset " + dataset.dir().string() +
                             ": the train split needs at least two clips with captions and two "
                             "frames (a contrastive batch needs negatives), got " +
                             std::to_string(raw.size()));
  std::vector<const MotionFeatures*> pointers;
  for (const MotionFeatures& f : raw) pointers.push_back(&f);
  set.stats = FeatureStats::compute(pointers);
  for (MotionFeatures& f : raw) {
    set.stats.normalize(f);
    set.features.push_back(
        torch::from_blob(f.values.data(), {f.rows, kFeatureDim}, torch::kFloat32).clone());
  }
  set.vocabulary = Vocabulary::build(all_captions, config.min_word_count);
  const Tokenizer tokenizer(set.vocabulary, config.max_words);
  set.ids.resize(set.captions.size());
  for (size_t i = 0; i < set.captions.size(); ++i)
    for (const std::string& c : set.captions[i]) set.ids[i].push_back(tokenizer.encode(c));
  return set;
}

// --out may be new, an empty folder or an evaluator bundle (replaced at the end); anything else
// would be lost, so it is refused before training.
void checkOut(const fs::path& out) {
  if (!fs::exists(out) || (fs::is_directory(out) && fs::is_empty(out))) return;
  if (!fs::exists(out / "manifest.json"))
    throw std::runtime_error(
        out.string() + " exists and is not a bundle (no manifest.json): choose another --out");
  const json m = Bundle::open(out).manifest();
  if (!m.contains("kind") || m["kind"] != "evaluator")
    throw std::runtime_error(out.string() +
                             " is a model bundle, not an evaluator bundle: choose another --out");
}

// Step s's batch: distinct clips (a partial Fisher-Yates shuffle), one caption each, a random
// window of long clips; all from a generator seeded by (seed, s).
struct StepBatch {
  MotionTensorBatch motion;
  WordBatch words;
  torch::Tensor same_caption;  // (B, B) bool
};

StepBatch drawBatch(const EvaluatorTrainSet& set, const EvaluatorConfig& config, uint64_t seed,
                    int step) {
  std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32),
                    static_cast<uint32_t>(step)};
  std::mt19937_64 rng(seq);
  const int64_t clips = static_cast<int64_t>(set.features.size());
  const int64_t batch = std::min<int64_t>(config.batch, clips);
  std::vector<int64_t> order(static_cast<size_t>(clips));
  for (int64_t i = 0; i < clips; ++i) order[static_cast<size_t>(i)] = i;
  std::vector<torch::Tensor> rows;
  std::vector<std::vector<int64_t>> ids;
  std::vector<const std::string*> texts;
  for (int64_t b = 0; b < batch; ++b) {
    const int64_t j = std::uniform_int_distribution<int64_t>(b, clips - 1)(rng);
    std::swap(order[static_cast<size_t>(b)], order[static_cast<size_t>(j)]);
    const size_t clip = static_cast<size_t>(order[static_cast<size_t>(b)]);
    const torch::Tensor& f = set.features[clip];
    int64_t start = 0;
    if (f.size(0) > config.max_rows)
      start = std::uniform_int_distribution<int64_t>(0, f.size(0) - config.max_rows)(rng);
    rows.push_back(f.slice(0, start, std::min<int64_t>(f.size(0), start + config.max_rows)));
    const size_t c = std::uniform_int_distribution<size_t>(0, set.ids[clip].size() - 1)(rng);
    ids.push_back(set.ids[clip][c]);
    texts.push_back(&set.captions[clip][c]);
  }
  StepBatch out{collateMotions(rows), collateWords(ids),
                torch::zeros({batch, batch}, torch::kBool)};
  auto same = out.same_caption.accessor<bool, 2>();
  for (int64_t a = 0; a < batch; ++a)
    for (int64_t b = 0; b < batch; ++b)
      same[a][b] = a != b && *texts[static_cast<size_t>(a)] == *texts[static_cast<size_t>(b)];
  return out;
}

void writeBundle(const EvaluatorTrainOptions& o, const EvaluatorConfig& config,
                 const EvaluatorTrainSet& set, const EvaluatorNet& net, int steps) {
  const std::string commit = gitCommit();
  BundleWriter w(o.out);
  w.setConfig(json::parse(evaluatorConfigJson(config)));
  w.setVocabulary(json::parse(set.vocabulary.toJson()));
  w.setStats(set.stats);
  w.setExtra("kind", "evaluator");
  w.setExtra("training", {{"command_line", o.command_line},
                          {"seed", o.seed},
                          {"steps", steps},
                          {"threads", torch::get_num_threads()},  // --resume is exact at this count
                          {"data", fs::absolute(o.data).lexically_normal().string()},
                          {"train_clips", set.features.size()},
                          {"final_temperature", net->temperature()},
                          {"git_commit", commit.empty() ? json(nullptr) : json(commit)}});
  w.addModule(kPart, *net);
  w.setCreatedBy(o.command_line, o.seed, commit);
  w.commit();
}

}  // namespace

fs::path evaluatorRunDir(const fs::path& out) {
  fs::path b = out;
  if (!b.has_filename()) b = b.parent_path();  // "out/" -> "out"
  return fs::path(b.string() + ".runs") / "evaluator";
}

void trainEvaluator(const EvaluatorTrainOptions& o,
                    const std::function<void(int step, int total, double loss)>& progress) {
  if (o.out.empty()) throw std::invalid_argument("evaluator: no output bundle given (--out)");
  if (o.data.empty()) throw std::invalid_argument("evaluator: no dataset given (--data)");
  // Two ranks would each train it and write the same bundle.
  requireOneProcess("evaluator", "its InfoNCE takes its negatives from the whole batch");
  if (o.steps < 0)
    throw std::invalid_argument("evaluator: steps: expected a positive count, got " +
                                std::to_string(o.steps));
  const EvaluatorConfig config = builtinEvaluatorConfig(o.config);
  const int steps = o.steps > 0 ? o.steps : config.steps;
  if (!fs::is_directory(o.data))
    throw std::runtime_error("dataset " + o.data.string() + ": no such folder");
  const Dataset dataset = Dataset::open(o.data);
  checkOut(o.out);
  const fs::path run_dir = evaluatorRunDir(o.out);
  const RunIdentity identity{{"stage", "evaluator"},
                             {"config", config.name},
                             {"data", dataset.fingerprint()},
                             {"seed", std::to_string(o.seed)}};
  if (o.resume) checkResumeCheckpoint(run_dir, steps, identity);

  setComputeThreads(o.threads > 0 ? o.threads : defaultTrainThreads());
  const auto set = std::make_shared<const EvaluatorTrainSet>(loadTrainSet(dataset, config));
  // The evaluator's own seed stream, apart from every generator stage's.
  const uint64_t seed = o.seed ^ 0xE7A1'0A7E'5EED'0001ull;
  torch::manual_seed(seed);
  EvaluatorNet net(config, set->vocabulary.size());

  TrainLoopOptions lo;
  lo.total_steps = steps;
  lo.lr = {config.lr, config.warmup_steps, steps, 0.1};
  lo.weight_decay = config.weight_decay;
  lo.grad_clip = config.grad_clip;
  lo.ema_decay = 0.0;
  lo.log_every = config.log_every;
  lo.checkpoint_every = config.checkpoint_every;
  lo.run_dir = run_dir;
  lo.resume = o.resume;
  lo.identity = identity;
  TrainLoop loop(lo);
  loop.addModule(kPart, net.ptr());
  if (progress)
    loop.onProgress([&](const TrainProgress& p) {
      const auto it = p.running_losses.find("loss");
      progress(p.step, p.total_steps, it == p.running_losses.end() ? 0.0 : it->second);
    });
  loop.run([&](int step) {
    const StepBatch b = drawBatch(*set, config, seed, step);
    net->train();
    const torch::Tensor loss =
        net->loss(net->embedText(b.words.ids, b.words.lengths),
                  net->embedMotion(b.motion.x, b.motion.lengths), b.same_caption);
    loss.backward();
    return std::map<std::string, double>{{"loss", loss.item<double>()},
                                         {"temperature", net->temperature()}};
  });
  net->eval();
  writeBundle(o, config, *set, net, steps);
}

}  // namespace xmogen
