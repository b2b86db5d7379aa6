// The evaluator (models/evaluator.h, models/evaluator_training.h): its InfoNCE loss falls, real
// test-split motions retrieve their own captions, `xmogen train evaluator` resumes exactly after a
// SIGKILL, and damaged bundles are refused saying what is wrong. Tiny config.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/dataset.h"
#include "core/safetensors.h"
#include "core/species_table.h"
#include "core/zoo_dataset.h"
#include "models/bundle.h"
#include "models/evaluator.h"
#include "models/evaluator_training.h"
#include "models/tensor_file.h"
#include "tests/models/checkpoint_kill.h"
#include "tests/models/child_process.h"
#include "tests/models/run_log.h"
#include "tests/run_command.h"
#include "tests/test_paths.h"

using xmogen::test::checkpointStep;
using xmogen::test::runUntilCheckpointThenKill;

namespace fs = std::filesystem;
using nlohmann::json;

namespace xmogen {
namespace {

constexpr int kFixtureSteps = 300;

// A zoo whose test split holds more than 32 clips (R-precision is taken in batches of 32) and an
// evaluator trained on it, made once per build of this binary: CTest runs each test case in a
// process of its own, so both are kept next to the binary in a folder named after its
// modification time, and a file lock makes parallel test processes wait for the first one.
struct EvaluatorFixture {
  fs::path zoo, bundle;
  EvaluatorFixture() {
    const fs::path exe = fs::read_symlink("/proc/self/exe");
    const std::string stamp = std::to_string(fs::last_write_time(exe).time_since_epoch().count());
    // Not in "fixtures": xmogen_model_test clears every other folder there when it retrains.
    const fs::path fixtures = exe.parent_path() / "evaluator_fixtures";
    const fs::path dir = fixtures / ("evaluator_" + stamp);
    fs::create_directories(dir);
    zoo = dir / "zoo";
    bundle = dir / "evaluator";
    const int lock = ::open((dir / "lock").c_str(), O_CREAT | O_RDWR, 0644);
    REQUIRE(lock >= 0);
    ::flock(lock, LOCK_EX);
    if (!fs::exists(bundle / "manifest.json")) {
      for (const auto& e : fs::directory_iterator(fixtures))
        if (e.path() != dir && e.path().filename().string().rfind("evaluator_", 0) == 0)
          fs::remove_all(e.path());
      ZooDatasetOptions z;
      z.out = zoo;
      z.clips = 800;  // 73 test clips: two batches of 32 per shuffle
      z.seed = 7;
      z.species = {"human_adult_man", "human_child_8y", "domestic_cat",
                   "dog_labrador",    "horse",          "giraffe"};
      z.jobs = 1;
      z.force = true;
      writeZooDataset(z, builtinSpecies());
      EvaluatorTrainOptions o;
      o.data = zoo;
      o.out = bundle;
      o.config = "tiny";
      o.steps = kFixtureSteps;
      o.threads = 1;
      o.seed = 1;
      o.command_line = "evaluator_test fixture";
      trainEvaluator(o);
    }
    ::flock(lock, LOCK_UN);
    ::close(lock);
  }
};

const EvaluatorFixture& fixture() {
  static EvaluatorFixture f;
  torch::set_num_threads(1);
  return f;
}

fs::path freshDir(const std::string& name) { return test::freshBundlePath("evaluator_" + name); }

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string openError(const fs::path& dir) {
  try {
    Evaluator::open(dir);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

// R-precision as T2M computes it (the metrics module will replace this local helper): the clips
// are shuffled into batches of 32, each motion ranks the batch's 32 captions (one random caption
// per clip) by Euclidean distance, and top-k is the share of motions whose own caption is among
// the k nearest. Ties count in the motion's favour only when strictly nearer captions are fewer
// than k. `repeats` shuffles, as the paper averages over repeats.
struct RPrecision {
  double top[3] = {0, 0, 0};
  int queries = 0;
};
RPrecision rPrecision(const Evaluator& evaluator, const Dataset& dataset, const std::string& split,
                      int repeats, uint64_t seed) {
  std::vector<MotionClip> clips;
  std::vector<std::vector<std::string>> captions;
  for (const std::string& id : dataset.split(split)) {
    const auto c = dataset.readCaptions(id);
    if (c.empty()) continue;
    clips.push_back(dataset.readClip(id));
    captions.emplace_back();
    for (const Caption& x : c) captions.back().push_back(x.text);
  }
  const torch::Tensor motions = evaluator.embedMotions(clips);
  std::mt19937_64 rng(seed);
  RPrecision r;
  const int n = static_cast<int>(clips.size());
  REQUIRE(n >= 32);
  std::vector<int64_t> order(static_cast<size_t>(n));
  for (int rep = 0; rep < repeats; ++rep) {
    for (int i = 0; i < n; ++i) order[static_cast<size_t>(i)] = i;
    std::shuffle(order.begin(), order.end(), rng);
    for (int begin = 0; begin + 32 <= n; begin += 32) {
      std::vector<int64_t> index(order.begin() + begin, order.begin() + begin + 32);
      std::vector<std::string> texts;
      for (int64_t i : index) {
        const auto& c = captions[static_cast<size_t>(i)];
        texts.push_back(c[std::uniform_int_distribution<size_t>(0, c.size() - 1)(rng)]);
      }
      const torch::Tensor d =
          torch::cdist(motions.index({torch::tensor(index)}), evaluator.embedTexts(texts));
      const torch::Tensor nearer = (d < d.diagonal().unsqueeze(1)).sum(1);  // (32,)
      for (int k = 0; k < 3; ++k) r.top[k] += (nearer <= k).sum().item<double>();
      r.queries += 32;
    }
  }
  for (double& t : r.top) t /= r.queries;
  return r;
}

double maxDifference(const TensorMap& a, const TensorMap& b) {
  REQUIRE(a.size() == b.size());
  double diff = 0;
  for (const auto& [name, t] : a)
    diff = std::max(
        diff, (t.to(torch::kFloat64) - b.at(name).to(torch::kFloat64)).abs().max().item<double>());
  return diff;
}

}  // namespace

TEST_CASE("evaluator: the shipped configs load, bad fields are refused naming them",
          "[evaluator]") {
  const EvaluatorConfig tiny = builtinEvaluatorConfig("tiny");
  const EvaluatorConfig def = builtinEvaluatorConfig("default");
  CHECK(tiny.name == "tiny");
  CHECK(def.name == "default");
  CHECK(def.dim == 256);
  CHECK(tiny.max_rows % 4 == 0);
  // The manifest form round-trips.
  const EvaluatorConfig back = parseEvaluatorConfig(evaluatorConfigJson(def), "test");
  CHECK(evaluatorConfigJson(back) == evaluatorConfigJson(def));
  CHECK_THROWS_WITH(builtinEvaluatorConfig("huge"),
                    Catch::Contains("unknown evaluator config 'huge'") && Catch::Contains("tiny") &&
                        Catch::Contains("default"));
  CHECK_THROWS_WITH(parseEvaluatorConfig(R"({"name": "x", "embedding": {"max_rows": 30}})", "f"),
                    Catch::Contains("f: embedding.max_rows") && Catch::Contains("multiple of 4"));
  CHECK_THROWS_WITH(parseEvaluatorConfig(R"({"name": "x", "train": {"batch": 1}})", "f"),
                    Catch::Contains("f: train.batch"));
  CHECK_THROWS_WITH(parseEvaluatorConfig(R"({"name": "x", "loss": {"temperature": 0}})", "f"),
                    Catch::Contains("f: loss.temperature"));
  CHECK_THROWS_WITH(parseEvaluatorConfig(R"({"name": "x", "text": {"widht": 3}})", "f"),
                    Catch::Contains("f: text.widht: unknown field"));
  CHECK_THROWS_WITH(parseEvaluatorConfig(R"({"name": "x", "ae": {}})", "f"),
                    Catch::Contains("f: ae: unknown section"));
}

TEST_CASE("evaluator: the InfoNCE loss falls by at least half", "[evaluator][train]") {
  const auto log = test::readRunLog(evaluatorRunDir(fixture().bundle) / "log.jsonl");
  REQUIRE(log.size() >= 2);
  // Each line is the mean over log_every steps: the first is close to chance, ln(32) = 3.47.
  const double first = log.front().at("loss").get<double>();
  const double last = log.back().at("loss").get<double>();
  WARN("evaluator InfoNCE loss: first " << first << ", last " << last << " after "
                                        << log.back().at("step").get<int>() << " steps");
  CHECK(log.back().at("step").get<int>() == kFixtureSteps);
  CHECK(last < 0.5 * first);
}

TEST_CASE("evaluator: real test-split motions retrieve their own captions (R-precision at 32)",
          "[evaluator][train]") {
  const Evaluator evaluator = Evaluator::open(fixture().bundle);
  const Dataset dataset = Dataset::open(fixture().zoo);
  const RPrecision test = rPrecision(evaluator, dataset, "test", 20, 5);
  WARN("evaluator R-precision on the test split (" << test.queries << " queries): top-1 "
                                                   << test.top[0] << ", top-2 " << test.top[1]
                                                   << ", top-3 " << test.top[2]);
  CHECK(test.top[0] <= test.top[1]);
  CHECK(test.top[1] <= test.top[2]);
  CHECK(test.top[2] >= 0.9);
  // Chance is 3/32: a motion ranked against captions of shuffled clips is no better than that.
}

TEST_CASE("evaluator: unit embeddings of width D, long clips cropped centrally, bad input refused",
          "[evaluator]") {
  const Evaluator evaluator = Evaluator::open(fixture().bundle);
  const Dataset dataset = Dataset::open(fixture().zoo);
  const MotionClip clip = dataset.readClip(dataset.split("test").front());
  const torch::Tensor m = evaluator.embedMotions({clip, clip});
  REQUIRE(m.sizes() == torch::IntArrayRef({2, evaluator.dim()}));
  CHECK(m.dtype() == torch::kFloat32);
  CHECK_FALSE(m.requires_grad());
  CHECK(torch::allclose(m.norm(2, 1), torch::ones({2}), 1e-5, 1e-5));
  CHECK(torch::allclose(m[0], m[1]));  // eval mode: no randomness
  const torch::Tensor t = evaluator.embedTexts({"a dog walks forward.", "a person jumps."});
  REQUIRE(t.sizes() == torch::IntArrayRef({2, evaluator.dim()}));
  CHECK(torch::allclose(t.norm(2, 1), torch::ones({2}), 1e-5, 1e-5));

  // A clip longer than max_rows rows embeds as its central max_rows rows: the rows of a crop of
  // frames [start, start + max_rows] (features are per frame pair, root-relative).
  const int max_rows = evaluator.config().max_rows;
  MotionClip longer(3 * max_rows + 2);  // 3 max_rows + 1 rows: an odd excess
  for (int f = 0; f < longer.frames; ++f) longer.setFrame(f, clip.frame(f % clip.frames));
  const int start = (longer.frames - 1 - max_rows) / 2;
  MotionClip middle(max_rows + 1);
  for (int f = 0; f < middle.frames; ++f) middle.setFrame(f, longer.frame(start + f));
  const torch::Tensor crop = evaluator.motionRows(longer);
  REQUIRE(crop.sizes() == torch::IntArrayRef({max_rows, 76}));
  CHECK((crop - evaluator.motionRows(middle)).abs().max().item<double>() < 1e-4);
  CHECK(torch::allclose(evaluator.embedMotions({longer}), evaluator.embedMotions({middle}), 1e-4,
                        1e-5));

  MotionClip one(1);
  CHECK_THROWS_WITH(evaluator.embedMotions({clip, one}),
                    Catch::Contains("motion 1") && Catch::Contains("at least 2 frames"));
  CHECK_THROWS_WITH(evaluator.embedTexts({"a dog walks.", "   "}), Catch::Contains("caption 1"));
  CHECK(evaluator.embedTexts({}).size(0) == 0);
}

TEST_CASE("evaluator: a SIGKILLed `xmogen train evaluator` resumes to the same weights",
          "[evaluator][train][resume]") {
  const std::string data = fixture().zoo.string();
  auto command = [&](const fs::path& out, const std::string& extra) {
    return std::string(XMOGEN_XMOGEN_EXE) + " train evaluator --data " + data +
           " --config tiny --threads 1 --steps 120 --seed 4 --out " + out.string() + extra;
  };
  const fs::path ref = freshDir("resume_ref"), out = freshDir("resume_killed");
  const auto reference = test::runCommand(command(ref, ""));
  INFO(reference.output);
  REQUIRE(reference.exit_code == 0);
  CHECK_THAT(reference.output, Catch::Contains("train evaluator: 120 steps"));

  const fs::path checkpoint = evaluatorRunDir(out) / "checkpoint.safetensors";
  const int killed_at = runUntilCheckpointThenKill(command(out, ""), checkpoint, 50);
  REQUIRE(killed_at < 120);                        // really interrupted
  CHECK_FALSE(fs::exists(out / "manifest.json"));  // the bundle is written at the end only
  const auto resumed = test::runCommand(command(out, " --resume"));
  INFO(resumed.output);
  REQUIRE(resumed.exit_code == 0);
  CHECK_THAT(resumed.output, Catch::Contains("resumed at " + std::to_string(killed_at)));
  const double diff =
      maxDifference(Bundle::open(ref).tensors("evaluator"), Bundle::open(out).tensors("evaluator"));
  WARN("evaluator resumed after SIGKILL at step " << killed_at << ": max weight difference "
                                                  << diff);
  CHECK(diff <= 1e-6);

  // The manifest says what it is and how it was made.
  const json m = Bundle::open(out).manifest();
  CHECK(m.at("kind") == "evaluator");
  CHECK(m.at("config").at("name") == "tiny");
  CHECK(m.at("training").at("seed") == 4);
  CHECK(m.at("training").at("steps") == 120);
  CHECK_THAT(m.at("created_by").at("command_line").get<std::string>(),
             Catch::Contains("train evaluator"));
  CHECK(m.at("files").contains("evaluator.safetensors"));
  CHECK(m.at("stats").at("mean").size() == 76);

  // Refusals, nothing written: --resume without a checkpoint, a model bundle as --out.
  const fs::path none = freshDir("resume_none");
  const auto no_checkpoint = test::runCommand(command(none, " --resume"));
  CHECK(no_checkpoint.exit_code != 0);
  CHECK_THAT(no_checkpoint.output, Catch::Contains("no checkpoint to resume from"));
  CHECK_FALSE(fs::exists(none / "manifest.json"));
  test::removeBundle(ref);
  test::removeBundle(out);
  test::removeBundle(none);
}

TEST_CASE("evaluator: a damaged bundle is refused naming the file or tensor", "[evaluator]") {
  const fs::path dir = freshDir("damaged");
  fs::copy(fixture().bundle, dir, fs::copy_options::recursive);
  REQUIRE_NOTHROW(Evaluator::open(dir));
  const fs::path part = dir / "evaluator.safetensors";

  SECTION("changed byte") {
    std::string bytes = readText(part);
    bytes[bytes.size() - 5] ^= 0x01;
    { std::ofstream(part, std::ios::binary) << bytes; }
    CHECK_THAT(openError(dir), Catch::Contains("evaluator.safetensors changed: sha256"));
  }
  SECTION("missing tensor") {
    // A self-consistent bundle (hashes match) whose part lacks one tensor.
    const Bundle b = Bundle::open(dir);
    TensorMap t = b.tensors("evaluator");
    REQUIRE(t.erase("text_output.bias") == 1);
    BundleWriter w(dir);
    w.setConfig(b.config());
    w.setVocabulary(b.vocabulary());
    w.setStats(b.stats());
    w.setExtra("kind", "evaluator");
    w.addPart("evaluator", t);
    w.commit();
    CHECK_THAT(openError(dir), Catch::Contains("evaluator.safetensors") &&
                                   Catch::Contains("'text_output.bias' is missing"));
  }
  SECTION("wrong shape") {
    // The manifest's config (not hashed) no longer matches the weights.
    json m = json::parse(readText(dir / "manifest.json"));
    m["config"]["embedding"]["dim"] = m["config"]["embedding"]["dim"].get<int>() + 8;
    writeFileAtomically(dir / "manifest.json", m.dump());
    CHECK_THAT(openError(dir), Catch::Contains("evaluator.safetensors") &&
                                   Catch::Contains("'motion_output.weight'"));
  }
  SECTION("not an evaluator") {
    json m = json::parse(readText(dir / "manifest.json"));
    m.erase("kind");
    writeFileAtomically(dir / "manifest.json", m.dump());
    CHECK_THAT(openError(dir), Catch::Contains(dir.string()) && Catch::Contains("kind") &&
                                   Catch::Contains("evaluator"));
  }
  SECTION("no folder") {
    CHECK_THAT(openError(dir / "nope"), Catch::Contains("nope") && Catch::Contains("manifest"));
  }
  test::removeBundle(dir);
}

}  // namespace xmogen
