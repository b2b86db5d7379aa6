// `xmogen train ... --variant NAME --from BUNDLE` (models/variant_training.h): which stages a
// variant copies, trains or leaves out, and a real run that copies the unchanged parts byte for
// byte and retrains the generator. Tiny config, the 150-clip test zoo.
#include <unistd.h>

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/sha256.h"
#include "models/bundle.h"
#include "models/config_variants.h"
#include "models/model_config.h"
#include "models/stage_training.h"
#include "models/variant_training.h"
#include "models/xmogen_model.h"
#include "tests/models/ae_test_zoo.h"
#include "tests/models/tiny_stage_run.h"
#include "tests/run_command.h"
#include "tests/test_paths.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace xmogen {
namespace {

fs::path freshDir(const std::string& name) { return test::freshBundlePath("variant_" + name); }

// A bundle of the tiny config with a one-element tensor per part: enough for the plan, which
// reads the config, the statistics and which parts exist.
fs::path minimalBundle(const std::string& name, const std::vector<std::string>& parts) {
  const fs::path dir = freshDir(name);
  BundleWriter w(dir);
  w.setConfig(builtinModelConfig("tiny"));
  w.setStats(test::aeTestZoo().readStats());
  w.setSpecies(json::object());
  for (const std::string& part : parts) w.addPart(part, {{"x", torch::zeros({1})}});
  w.commit();
  return dir;
}

StageRunOptions variantRun(const std::string& variant, const fs::path& from, const fs::path& out) {
  StageRunOptions o;
  o.data = test::aeTestZoo().dir();
  o.config = "tiny";
  o.variant = variant;
  o.from = from;
  o.bundle = out;
  o.threads = 1;
  return o;
}

using Stages = std::vector<std::string>;

// The base bundle B: every stage of the tiny config, `steps` steps each.
fs::path trainBase(const std::string& name, int steps) {
  const fs::path base = freshDir(name);
  for (const std::string& stage : trainStages()) {
    trainStage(test::tinyStageRun(stage, base, steps));
  }
  return base;
}

}  // namespace

TEST_CASE("variant plan: the stages each shipped variant copies, trains and leaves out",
          "[variants]") {
  const fs::path from =
      minimalBundle("plan_from", {"textenc", "cgae", "ae", "mcm", "gen", "length"});
  const fs::path out = freshDir("plan_out");
  struct Expected {
    const char* variant;
    Stages copied, retrained, dropped;
  };
  const std::vector<Expected> expected{
      {"no_words", {"textenc", "cgae", "ae", "mcm"}, {"gen"}, {}},
      {"no_cgae", {"textenc", "cgae", "ae", "mcm"}, {"gen"}, {}},
      {"no_mcm", {"textenc", "cgae", "ae", "mcm"}, {"gen"}, {}},
      {"no_morph", {"textenc", "cgae"}, {"ae", "mcm", "gen"}, {}},
      {"mardm_like", {"textenc", "cgae"}, {"ae", "mcm", "gen"}, {}},
      {"ae_vq", {"textenc", "cgae"}, {"ae"}, {"mcm", "gen"}},
      {"ae_fsq", {"textenc", "cgae"}, {"ae"}, {"mcm", "gen"}},
      {"ae_rvq", {"textenc", "cgae"}, {"ae"}, {"mcm", "gen"}},
      {"ae8k", {"textenc", "cgae"}, {"ae", "mcm", "gen"}, {}},
      {"ae32k", {"textenc", "cgae"}, {"ae", "mcm", "gen"}, {}},
  };
  for (const Expected& e : expected) {
    INFO(e.variant);
    const VariantPlan plan = planVariantRun(variantRun(e.variant, from, out));
    CHECK(plan.config_name == std::string("tiny+") + e.variant);
    CHECK(plan.copied == e.copied);
    CHECK(plan.retrained == e.retrained);
    CHECK(plan.dropped == e.dropped);
  }
  // A part missing from --from is trained; so is everything that reads it.
  const fs::path partial = minimalBundle("plan_partial", {"textenc", "cgae", "mcm", "gen"});
  const VariantPlan p = planVariantRun(variantRun("no_words", partial, out));
  CHECK(p.copied == Stages{"textenc", "cgae"});
  CHECK(p.retrained == Stages{"ae", "mcm", "gen"});
  // Refusals name what is wrong; nothing is written.
  CHECK_THROWS_WITH(planVariantRun(variantRun("no_wings", from, out)),
                    Catch::Contains("unknown variant 'no_wings'"));
  StageRunOptions other = variantRun("no_words", from, out);
  other.config = "default";
  CHECK_THROWS_WITH(planVariantRun(other),
                    Catch::Contains("made with config 'tiny', not 'default'"));
  CHECK_THROWS_WITH(planVariantRun(variantRun("no_words", out, from)),
                    Catch::Contains("not a bundle"));
  CHECK_THROWS_WITH(planVariantRun(variantRun("no_words", from, from)),
                    Catch::Contains("made with config 'tiny', not 'tiny+no_words'"));
  CHECK_FALSE(fs::exists(out));
  test::removeBundle(from);
  test::removeBundle(partial);
}

TEST_CASE("variant run: `train all --variant no_words --from B` copies four parts, trains gen",
          "[variants][stage_training]") {
  const fs::path base = trainBase("base", 20), out = freshDir("no_words");
  const std::string zoo = test::aeTestZoo().dir().string();
  const std::string command = std::string(XMOGEN_XMOGEN_EXE) + " train all --data " + zoo +
                              " --config tiny --threads 1 --steps 20 --variant no_words --from " +
                              base.string() + " --out " + out.string();
  const auto r = test::runCommand(command);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("copied textenc, cgae, ae, mcm; trains gen") != std::string::npos);
  CHECK(r.output.find("train gen:") != std::string::npos);
  CHECK(r.output.find("train ae:") == std::string::npos);

  const Bundle b = Bundle::open(base), v = Bundle::open(out);
  CHECK(v.configName() == "tiny+no_words");
  CHECK(v.config().at("mtrans").at("use_words") == false);
  for (const char* part : {"textenc", "cgae", "ae", "mcm"}) {
    INFO(part);
    const std::string file = std::string(part) + ".safetensors";
    CHECK(sha256File(v.dir() / file) == sha256File(b.dir() / file));
    CHECK(v.manifest().at("files").at(file).at("sha256") ==
          b.manifest().at("files").at(file).at("sha256"));
    const json& record = v.manifest().at("stages").at(part);
    CHECK(record.at("copied_from").at("bundle") == fs::absolute(base).lexically_normal().string());
    CHECK(record.at("copied_from").at("config") == "tiny");
    CHECK(record.at("copied_from").at("sha256").at(part) ==
          b.manifest().at("files").at(file).at("sha256"));
    CHECK(record.at("steps") == 20);  // the original run's record travels with the part
    CHECK_FALSE(fs::exists(stageRunDir(out, part)));
  }
  CHECK(v.vocabulary() == b.vocabulary());
  CHECK(sha256File(v.dir() / "gen.safetensors") != sha256File(b.dir() / "gen.safetensors"));
  CHECK_FALSE(v.manifest().at("stages").at("gen").contains("copied_from"));
  CHECK(v.manifest()
            .at("stages")
            .at("gen")
            .at("command_line")
            .get<std::string>()
            .find("--variant no_words") != std::string::npos);
  CHECK(fs::exists(stageRunDir(out, "gen") / "log.jsonl"));
  CHECK(v.hasPart("length"));

  // A stage the variant does not change is refused by name (it would be copied, not trained);
  // --from without --variant is a usage error.
  const fs::path again = freshDir("again");
  const auto refused = test::runCommand(std::string(XMOGEN_XMOGEN_EXE) + " train ae --data " + zoo +
                                        " --config tiny --variant no_words --from " +
                                        base.string() + " --out " + again.string());
  CHECK(refused.exit_code == 1);
  CHECK(refused.output.find("does not change stage ae") != std::string::npos);
  const auto usage =
      test::runCommand(std::string(XMOGEN_XMOGEN_EXE) + " train all --data " + zoo +
                       " --config tiny --from " + base.string() + " --out " + again.string());
  CHECK(usage.exit_code == 2);
  CHECK(usage.output.find("--from needs --variant") != std::string::npos);
  // A stage whose upstream the variant retrains (no_morph changes the AE, gen needs it) is
  // refused before anything is copied.
  const auto upstream = test::runCommand(std::string(XMOGEN_XMOGEN_EXE) + " train gen --data " +
                                         zoo + " --config tiny --variant no_morph --from " +
                                         base.string() + " --out " + again.string());
  CHECK(upstream.exit_code == 1);
  CHECK(upstream.output.find("needs the 'ae' part") != std::string::npos);
  CHECK_FALSE(fs::exists(again));
  test::removeBundle(base);
  test::removeBundle(out);
}

TEST_CASE("variant run: the MARDM-like baseline trains ae, mcm, gen from B and generates",
          "[variants][stage_training]") {
  const fs::path base = trainBase("mardm_base", 10), out = freshDir("mardm_like");
  const auto r = test::runCommand(std::string(XMOGEN_XMOGEN_EXE) + " train all --data " +
                                  test::aeTestZoo().dir().string() +
                                  " --config tiny --threads 1 --steps 10 --variant mardm_like "
                                  "--from " +
                                  base.string() + " --out " + out.string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("copied textenc, cgae; trains ae, mcm, gen") != std::string::npos);
  const Bundle b = Bundle::open(base), v = Bundle::open(out);
  for (const char* part : {"textenc", "cgae"})
    CHECK(sha256File(v.dir() / (std::string(part) + ".safetensors")) ==
          sha256File(b.dir() / (std::string(part) + ".safetensors")));
  CHECK(v.config().at("mtrans").at("text_mode") == "adaln");
  // The generator has no cross-attention weights, and the bundle opens and samples through the
  // same model object the CLI uses, deterministically.
  for (const auto& [name, info] :
       v.manifest().at("files").at("gen.safetensors").at("tensors").items())
    CHECK(name.find("cross_") == std::string::npos);
  const auto model = XMoGenModel::open(out, "tiny+mardm_like");
  const GenerationSettings settings = model->defaultSettings();
  const std::vector<MotionRequest> requests{{"a cat walks forward", "domestic_cat", 48, 7, 0}};
  const auto first = model->generate(requests, settings),
             again = model->generate(requests, settings);
  REQUIRE(first.size() == 1);
  CHECK(first[0].clip.frames == 48);
  CHECK(first[0].clip.xyz == again[0].clip.xyz);
  test::removeBundle(base);
  test::removeBundle(out);
}

}  // namespace xmogen
