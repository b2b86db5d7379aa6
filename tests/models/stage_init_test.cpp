// Fine-tuning (models/stage_init.h): `train ae|mcm|gen --init BUNDLE` starts from the init's
// weights, reads the new data through the init's feature statistics, keeps the init's species
// and adds the new data's, and is refused where it cannot mean what it says. Tiny config: the
// init is trained on the 150-clip test zoo, the new data is a zoo of three other species.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "core/species_table.h"
#include "core/zoo_dataset.h"
#include "models/bundle.h"
#include "models/model_config.h"
#include "models/motion_ae.h"
#include "models/stage_init.h"
#include "models/stage_training.h"
#include "models/tensor_file.h"
#include "models/xmogen_model.h"
#include "tests/models/ae_test_zoo.h"
#include "tests/models/run_log.h"
#include "tests/models/tiny_stage_run.h"
#include "tests/run_command.h"
#include "tests/test_paths.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace xmogen {
namespace {

double firstLogged(const fs::path& run_dir, const std::string& key) {
  const auto lines = test::readRunLog(run_dir / "log.jsonl");
  REQUIRE_FALSE(lines.empty());
  return lines.front().at(key).get<double>();
}

double lastLogged(const fs::path& run_dir, const std::string& key) {
  const auto lines = test::readRunLog(run_dir / "log.jsonl");
  REQUIRE_FALSE(lines.empty());
  return lines.back().at(key).get<double>();
}

std::set<std::string> speciesIds(const json& table) {
  std::set<std::string> ids;
  for (const json& s : table.at("species")) ids.insert(s.at("id").get<std::string>());
  return ids;
}

// Three species the init never saw, in their own zoo (other feature statistics).
const fs::path& otherZoo() {
  static const fs::path dir = [] {
    const fs::path d = test::freshTempPath("init_other_zoo");
    ZooDatasetOptions o;
    o.out = d;
    o.clips = 60;
    o.seed = 11;
    o.species = {"tiger", "african_bush_elephant", "red_kangaroo"};
    o.jobs = 1;
    o.force = true;
    writeZooDataset(o, builtinSpecies());
    return d;
  }();
  return dir;
}

// The init: every stage, trained briefly on the test zoo (once per process).
const fs::path& initBundle() {
  static const fs::path dir = [] {
    const fs::path d = test::freshBundlePath("init_source");
    trainStage(test::tinyStageRun("textenc", d, 20));
    trainStage(test::tinyStageRun("cgae", d, 20));
    trainStage(test::tinyStageRun("ae", d, 80));
    trainStage(test::tinyStageRun("mcm", d, 20));
    trainStage(test::tinyStageRun("gen", d, 60));
    return d;
  }();
  return dir;
}

// A copy of `init` whose AE has random weights: a start that knows nothing, all else the same.
void copyWithRandomAe(const Bundle& init, const fs::path& out) {
  BundleWriter w(out);
  w.setConfig(init.config());
  w.setVocabulary(init.vocabulary());
  w.setSpecies(init.species());
  w.setStats(init.stats());
  for (const std::string& part : init.parts())
    if (part != "ae") w.addPart(part, init.tensors(part));
  torch::manual_seed(99);
  MotionAe ae(builtinModelConfig("tiny").ae, init.stats());
  w.addModule("ae", *ae);
  w.commit();
}

StageRunOptions fineTune(const std::string& stage, const fs::path& out, int steps) {
  StageRunOptions o = test::tinyStageRun(stage, out, steps);
  o.data = otherZoo();
  o.init = initBundle();
  return o;
}

}  // namespace

TEST_CASE("fine-tuning: ae and gen start from the init's weights, statistics and species",
          "[stage_training][init]") {
  const Bundle init = Bundle::open(initBundle());
  const Dataset other = Dataset::open(otherZoo());
  // The precondition of the whole test: the new data has statistics of its own.
  REQUIRE(other.readStats().mean != init.stats().mean);

  const fs::path out = test::freshBundlePath("init_ae");
  const StageRunResult ae = trainStage(fineTune("ae", out, 40));
  CHECK(ae.initialised == std::vector<std::string>{"ae"});
  CHECK(ae.fresh.empty());

  // The only difference a start can make: the same fine-tune from a copy of the init whose AE
  // is random (the same statistics, data, seed and schedule). The init's weights start far ahead.
  const fs::path random_init = test::freshBundlePath("init_random_ae");
  copyWithRandomAe(init, random_init);
  const fs::path scratch = test::freshBundlePath("init_ae_scratch");
  StageRunOptions from_random = fineTune("ae", scratch, 40);
  from_random.init = random_init;
  const StageRunResult s = trainStage(from_random);
  const double tuned_first = firstLogged(ae.run_dir, "recon");
  const double random_first = firstLogged(s.run_dir, "recon");
  WARN("ae recon on new species, first 10 steps: from the init "
       << tuned_first << ", from random weights " << random_first << "; last "
       << lastLogged(ae.run_dir, "recon") << " and " << lastLogged(s.run_dir, "recon"));
  CHECK(tuned_first < 0.5 * random_first);
  CHECK(lastLogged(ae.run_dir, "recon") < tuned_first);  // and it still learns the new data

  const Bundle tuned = Bundle::open(out);
  // Read through the init's statistics, not the new data's: the weights' own space.
  CHECK(tuned.stats().mean == init.stats().mean);
  CHECK(tuned.stats().std == init.stats().std);
  // A new --out is a copy of the init with the stage replaced.
  for (const char* part : {"textenc", "cgae", "mcm", "gen", "length"}) {
    INFO(part);
    REQUIRE(tuned.hasPart(part));
    CHECK(tuned.manifest().at("files").at(std::string(part) + ".safetensors").at("sha256") ==
          init.manifest().at("files").at(std::string(part) + ".safetensors").at("sha256"));
  }
  CHECK(tuned.manifest().at("files").at("ae.safetensors").at("sha256") !=
        init.manifest().at("files").at("ae.safetensors").at("sha256"));
  // The init's species, and the new data's added.
  std::set<std::string> expected = speciesIds(init.species());
  for (const char* id : {"tiger", "african_bush_elephant", "red_kangaroo"}) expected.insert(id);
  CHECK(speciesIds(tuned.species()) == expected);
  const json& record = tuned.manifest().at("stages").at("ae").at("initialised_from");
  CHECK(record.at("loaded").at("ae") ==
        init.manifest().at("files").at("ae.safetensors").at("sha256"));
  CHECK(record.at("bundle").get<std::string>() ==
        fs::absolute(initBundle()).lexically_normal().string());
  // The init's record of the other stages stays: those parts are its.
  CHECK(tuned.manifest().at("stages").at("gen") == init.manifest().at("stages").at("gen"));

  // gen on the fine-tuned AE: the generator starts from the init's, and is within reach of
  // where the init's own run ended rather than where it began.
  const StageRunResult gen = trainStage(fineTune("gen", out, 20));
  CHECK(std::find(gen.initialised.begin(), gen.initialised.end(), "gen") != gen.initialised.end());
  CHECK(gen.initialised.size() + gen.fresh.size() == 2);  // gen, length
  const fs::path init_gen_run = stageRunDir(initBundle(), "gen");
  const double init_first = firstLogged(init_gen_run, "flow");
  const double tuned_gen_first = firstLogged(gen.run_dir, "flow");
  WARN("gen flow, first 10 steps: fine-tune " << tuned_gen_first << "; the init's own run "
                                              << init_first << " -> "
                                              << lastLogged(init_gen_run, "flow"));
  CHECK(tuned_gen_first < 0.7 * init_first);

  // The fine-tuned bundle loads and generates a species of the init and one of the new data.
  const auto model = XMoGenModel::open(out);
  for (const char* species : {"human_adult_man", "tiger"}) {
    INFO(species);
    MotionRequest r;
    r.prompt = "an animal walks forward";
    r.species = species;
    r.frames = model->minFrames();
    r.seed = 1;
    const auto motions = model->generate({r}, model->defaultSettings());
    REQUIRE(motions.size() == 1);
    CHECK(motions[0].clip.frames == model->minFrames());
    CHECK(motions[0].resolved_as == species);
  }
  test::removeBundle(out);
  test::removeBundle(scratch);
  test::removeBundle(random_init);
}

TEST_CASE("fine-tuning: what --init refuses, before anything is written",
          "[stage_training][init]") {
  const fs::path out = test::freshBundlePath("init_refused");
  // Stages that take no --init.
  for (const char* stage : {"textenc", "cgae"}) {
    INFO(stage);
    CHECK_THROWS_WITH(checkStageRequest(fineTune(stage, out, 2)),
                      Catch::Contains("--init fine-tunes ae, mcm or gen"));
  }
  // A bundle of another config; a folder that is no bundle; one without the stage's part.
  StageRunOptions other_config = fineTune("ae", out, 2);
  other_config.config = "default";
  CHECK_THROWS_WITH(checkStageRequest(other_config), Catch::Contains("config 'tiny'"));
  StageRunOptions not_bundle = fineTune("ae", out, 2);
  not_bundle.init = otherZoo();
  CHECK_THROWS_WITH(checkStageRequest(not_bundle), Catch::Contains("not a model bundle"));
  const fs::path ae_only = test::freshBundlePath("init_ae_only");
  trainStage(test::tinyStageRun("ae", ae_only, 10));
  StageRunOptions no_gen = fineTune("gen", out, 2);
  no_gen.init = ae_only;
  CHECK_THROWS_WITH(checkStageRequest(no_gen), Catch::Contains("has no 'gen' part"));
  // With a variant.
  StageRunOptions variant = fineTune("ae", out, 2);
  variant.variant = "no_mcm";
  CHECK_THROWS_AS(checkStageRequest(variant), std::invalid_argument);
  CHECK_FALSE(fs::exists(out));

  // An existing --out trained on its own data's statistics cannot take the init's.
  const fs::path own = test::freshBundlePath("init_own_stats");
  StageRunOptions own_run = test::tinyStageRun("ae", own, 10);
  own_run.data = otherZoo();
  trainStage(own_run);
  CHECK_THROWS_WITH(checkStageRequest(fineTune("ae", own, 2)),
                    Catch::Contains("other feature statistics than --init"));

  // A fine-tune's checkpoint resumes only as a fine-tune from the same init.
  const fs::path tuned = test::freshBundlePath("init_resume");
  trainStage(fineTune("mcm", tuned, 10));
  StageRunOptions resume = fineTune("mcm", tuned, 10);
  resume.resume = true;
  CHECK_NOTHROW(checkResumable(resume));
  resume.init.clear();
  CHECK_THROWS_WITH(checkStageRequest(resume), Catch::Contains("other feature statistics"));
  StageRunOptions other_init = fineTune("mcm", tuned, 10);
  other_init.resume = true;
  other_init.init = ae_only;
  CHECK_THROWS_WITH(checkStageRequest(other_init), Catch::Contains("has no 'mcm' part"));

  // gen learns from captions: data without any (a BVH import without --captions) says how to
  // give it some, and nothing is written.
  const fs::path uncaptioned = test::freshTempPath("init_uncaptioned_zoo");
  fs::copy(otherZoo(), uncaptioned, fs::copy_options::recursive);
  for (const auto& e : fs::directory_iterator(uncaptioned / "texts"))
    std::ofstream(e.path(), std::ios::trunc);  // every caption file empty
  const fs::path no_text_out = test::freshBundlePath("init_uncaptioned");
  StageRunOptions no_text = fineTune("gen", no_text_out, 2);
  no_text.data = uncaptioned;
  CHECK_THROWS_WITH(trainStage(no_text),
                    Catch::Contains("no captioned clips") && Catch::Contains("--captions"));
  CHECK_FALSE(fs::exists(no_text_out));
  fs::remove_all(uncaptioned);

  // The CLI: usage errors (exit 2) for what no bundle could make right.
  const std::string base = std::string(XMOGEN_XMOGEN_EXE) + " train ";
  const std::string rest = " --data " + otherZoo().string() + " --config tiny --out " +
                           out.string() + " --init " + initBundle().string();
  for (const std::string& args : {std::string("all") + rest, std::string("evaluator") + rest,
                                  std::string("ae") + rest + " --variant no_mcm"}) {
    INFO(args);
    const auto r = test::runCommand(base + args);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("--init"));
  }
  CHECK_FALSE(fs::exists(out));
  for (const fs::path& p : {ae_only, own, tuned}) test::removeBundle(p);
}

TEST_CASE("fine-tuning: a module that does not fit the init's part trains from scratch",
          "[stage_training][init]") {
  const Bundle init = Bundle::open(initBundle());
  // The length estimator's token range is a layout: another range is another module.
  torch::nn::Linear fits_nothing(3, 4);
  CHECK_THAT(initMismatch(init, "length", *fits_nothing), Catch::Contains("tensor '"));
  CHECK_THAT(initMismatch(init, "nosuch", *fits_nothing), Catch::Contains("no 'nosuch' part"));
  // A module of the init's own shape loads, every tensor as the init has it.
  MotionAe ae(builtinModelConfig("tiny").ae, init.stats());
  CHECK(initMismatch(init, "ae", *ae).empty());
  const json record = initialiseFromBundle(init, {{"ae", ae.ptr()}});
  CHECK(record.at("fresh").empty());
  const TensorMap loaded = moduleTensors(*ae), shipped = init.tensors("ae");
  REQUIRE(loaded.size() == shipped.size());
  for (const auto& [name, t] : shipped) CHECK(torch::equal(loaded.at(name), t));
  const TensorMap length = init.tensors("length");
  REQUIRE(length.count("token_range"));

  // The species tables: the init's entries win, the new ids are appended in their order.
  const json a = {{"species", json::array({{{"id", "x"}, {"v", 1}}, {{"id", "y"}, {"v", 1}}})}};
  const json b = {{"species", json::array({{{"id", "y"}, {"v", 2}}, {{"id", "z"}, {"v", 2}}})}};
  const json merged = mergedSpeciesTable(a, b);
  REQUIRE(merged.at("species").size() == 3);
  CHECK(merged.at("species")[1].at("v") == 1);
  CHECK(merged.at("species")[2].at("id") == "z");
  CHECK(initIdentity(nullptr, "ae") == "none");
  CHECK(initIdentity(&init, "gen").find("gen:") == 0);
}

}  // namespace xmogen
