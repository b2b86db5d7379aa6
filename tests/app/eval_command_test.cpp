// `xmogen eval` as a user meets it: a table of every metric with a Real row, the ablation and
// compressor tables listing variants that are not trained with the command that trains them,
// JSON written atomically, and bad options refused before any work. A tiny bundle and a tiny
// evaluator are trained once through the CLI (the evaluator's quality is tested in
// tests/models/evaluator_test.cpp, the metrics' values in tests/models/eval_metrics_test.cpp).
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "core/species_table.h"
#include "core/zoo_dataset.h"
#include "run_command.h"
#include "test_paths.h"

#if XMOGEN_HAVE_TORCH

namespace fs = std::filesystem;
using xmogen::test::runCommand;
using xmogen::test::xmogenExe;

namespace {

struct TinyEval {
  fs::path root = xmogen::test::freshTempPath("eval_cli");
  fs::path zoo = root / "zoo", bundle = root / "tiny", evaluator = root / "evaluator";
  TinyEval() {
    fs::create_directories(root);
    xmogen::ZooDatasetOptions o;
    o.out = zoo;
    o.clips = 120;
    o.seed = 4;
    o.species = {"human_adult_man", "dog_labrador", "horse", "domestic_cat", "okapi"};
    o.unseen = {"okapi"};
    o.jobs = 1;
    xmogen::writeZooDataset(o, xmogen::builtinSpecies());
    auto r = runCommand(xmogenExe() + " train all --config tiny --steps 20 --threads 1 --data " +
                        zoo.string() + " --out " + bundle.string());
    REQUIRE(r.exit_code == 0);
    r = runCommand(xmogenExe() + " train evaluator --config tiny --steps 60 --threads 1 --data " +
                   zoo.string() + " --out " + evaluator.string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
  }
  ~TinyEval() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
  std::string base(const std::string& extra = "") const { return base(bundle, extra); }
  std::string base(const fs::path& model, const std::string& extra) const {
    return xmogenExe() + " eval --data " + zoo.string() + " --model " + model.string() +
           " --evaluator " + evaluator.string() + " --threads 1 " + extra;
  }
};

const TinyEval& tinyEval() {
  static TinyEval e;
  return e;
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST_CASE("eval cli: the generation table has a Real row and every metric over the repeats",
          "[cli][eval]") {
  const TinyEval& e = tinyEval();
  const fs::path json = e.root / "generation.json";
  const auto r = runCommand(e.base("--repeats 2 --max-texts 12 --json " + json.string()));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("Top-1") != std::string::npos);
  CHECK(r.output.find("Real") != std::string::npos);
  CHECK(r.output.find("x 2 repeats in") != std::string::npos);
  // Fewer than 32 texts (the tiny split has 8) make R-precision batches of 8, not 32: said, so
  // that the figures are not taken for those of 32.
  CHECK(r.output.find("texts, fewer than the R-precision batch of 32") != std::string::npos);
  const nlohmann::json j = readJson(json);
  REQUIRE(j["rows"].size() == 2);
  CHECK(j["rows"][0]["name"] == "Real");
  CHECK(j["rows"][1]["name"] == "X-MoGen");
  CHECK(j["repeats"] == 2);
  for (const auto& row : j["rows"]) {
    const auto& m = row["metrics"];
    for (const char* key : {"top1", "top2", "top3", "fid", "fid_mean", "mm_dist", "diversity",
                            "mme", "skate_speed", "skate_share", "penetration"}) {
      INFO(row["name"] << " " << key);
      REQUIRE(m.contains(key));
      CHECK(m[key]["n"] == 2);
      CHECK(m[key]["mean"].get<double>() >= 0);
      CHECK(m[key]["half_width"].get<double>() >= 0);
    }
    // The means' part of FID is a part of it.
    CHECK(m["fid_mean"]["mean"].get<double>() <= m["fid"]["mean"].get<double>() + 1e-12);
    CHECK(m["top1"]["mean"].get<double>() <= m["top2"]["mean"].get<double>());
    CHECK(m["top2"]["mean"].get<double>() <= m["top3"]["mean"].get<double>());
    CHECK(m["top3"]["mean"].get<double>() <= 1.0);
  }
  // A 20-step model is far from the data: the evaluator must see it.
  CHECK(j["rows"][0]["metrics"]["fid"]["mean"].get<double>() <
        j["rows"][1]["metrics"]["fid"]["mean"].get<double>());
  // MultiModality: 30 generations of each text (here the 4 evaluated), 10 pairs each.
  const fs::path mm_json = e.root / "mm.json";
  const auto mm =
      runCommand(e.base("--multimodality --repeats 1 --max-texts 4 --json " + mm_json.string()));
  INFO(mm.output);
  REQUIRE(mm.exit_code == 0);
  CHECK(mm.output.find("MModality") != std::string::npos);
  const nlohmann::json mmj = readJson(mm_json);
  CHECK(mmj["rows"][1]["metrics"]["multimodality"]["mean"].get<double>() > 0);
  CHECK_FALSE(mmj["rows"][0]["metrics"].contains("multimodality"));  // not for real motions
  // The held-out species' split works the same way.
  const auto unseen = runCommand(e.base("--split test_unseen --repeats 1 --max-texts 6"));
  INFO(unseen.output);
  CHECK(unseen.exit_code == 0);
  CHECK(unseen.output.find("split test_unseen") != std::string::npos);
  // Generation options are chosen on the validation clips; the JSON says which were used.
  const fs::path val_json = e.root / "val.json";
  const auto val =
      runCommand(e.base("--split val --guidance 2.5 --temperature 0.8 --repeats 1 "
                        "--max-texts 6 --json " +
                        val_json.string()));
  INFO(val.output);
  REQUIRE(val.exit_code == 0);
  const nlohmann::json vj = readJson(val_json);
  CHECK(vj["split"] == "val");
  CHECK(vj["info"]["guidance"] == "2.5");
  CHECK(vj["info"]["temperature"] == "0.8");
  CHECK(vj["info"]["foot_cleanup"] == "on");
  CHECK(j["info"]["guidance"] == "2");  // the tiny config's own, above
}

TEST_CASE("eval cli: --by-species splits MME, skating and penetration by species", "[cli][eval]") {
  const TinyEval& e = tinyEval();
  const fs::path json = e.root / "by_species.json";
  const auto r =
      runCommand(e.base("--by-species --repeats 2 --max-texts 16 --json " + json.string()));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = readJson(json);
  REQUIRE(j["rows"].size() > 2);
  CHECK(j["rows"][0]["name"] == "Real");
  CHECK(j["rows"][1]["name"] == "X-MoGen");
  std::set<std::string> real_species, model_species;
  for (size_t i = 2; i < j["rows"].size(); ++i) {
    const std::string name = j["rows"][i]["name"];
    const auto slash = name.find(" / ");
    REQUIRE(slash != std::string::npos);
    const std::string row = name.substr(0, slash), species = name.substr(slash + 3);
    (row == "Real" ? real_species : model_species).insert(species);
    CHECK((row == "Real" || row == "X-MoGen"));
    const auto& m = j["rows"][i]["metrics"];
    // Only the metrics that a species' own clips define.
    CHECK_FALSE(m.contains("top1"));
    CHECK_FALSE(m.contains("fid"));
    for (const char* key : {"mme", "skate_speed", "skate_share", "penetration"}) {
      INFO(name << " " << key);
      REQUIRE(m.contains(key));
      CHECK(m[key]["n"] == 2);
    }
    if (row == "Real") CHECK(m["mme"]["mean"].get<double>() < 1e-3);  // the clips' own bones
  }
  // The test split holds the seen species (the okapi is test_unseen's), each row gets them all.
  CHECK(real_species == model_species);
  CHECK(real_species.size() >= 2);
  CHECK(real_species.count("okapi") == 0);
  // A row's pooled figure is a weighted mean of its species' figures: between their extremes.
  for (const std::string row : {"Real", "X-MoGen"}) {
    const auto& pooled = j["rows"][row == "Real" ? 0 : 1]["metrics"];
    for (const char* key : {"mme", "skate_speed", "penetration"}) {
      double lo = 1e9, hi = -1e9;
      for (size_t i = 2; i < j["rows"].size(); ++i)
        if (j["rows"][i]["name"].get<std::string>().rfind(row + " / ", 0) == 0) {
          const double v = j["rows"][i]["metrics"][key]["mean"];
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
      INFO(row << " " << key);
      CHECK(pooled[key]["mean"].get<double>() >= lo - 1e-9);
      CHECK(pooled[key]["mean"].get<double>() <= hi + 1e-9);
    }
  }
  CHECK(r.output.find("X-MoGen / ") != std::string::npos);
  // The compressors table has no skating to split.
  const auto c = runCommand(e.base("--table compressors --by-species --repeats 1"));
  CHECK(c.exit_code == 2);
  CHECK(c.output.find("--by-species") != std::string::npos);
}

TEST_CASE(
    "eval cli: --skeleton reference generates on the dataset's bones, separating the "
    "prior's error",
    "[cli][eval]") {
  const TinyEval& e = tinyEval();
  double mme[2] = {0, 0};
  for (const std::string skeleton : {"cgae", "reference"}) {
    const fs::path json = e.root / ("skeleton_" + skeleton + ".json");
    const auto r = runCommand(e.base("--split test_unseen --repeats 2 --max-texts 16 --skeleton " +
                                     skeleton + " --json " + json.string()));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const nlohmann::json j = readJson(json);
    CHECK(j["info"]["skeleton"] == skeleton);
    REQUIRE(j["rows"][1]["name"] == "X-MoGen");
    mme[skeleton == "reference"] = j["rows"][1]["metrics"]["mme"]["mean"];
  }
  // The okapi was held out of the CGAE's training: its predicted bones are off by more than a
  // millimetre, while on its measured bones the generated motion has them (fitted exactly).
  CHECK(mme[0] > 1e-3);
  CHECK(mme[1] < 1e-4);
  const auto bad = runCommand(e.base("--skeleton measured"));
  CHECK(bad.exit_code == 2);
  CHECK(bad.output.find("expected cgae or reference") != std::string::npos);
  CHECK(runCommand(e.base("--table compressors --skeleton reference")).exit_code == 2);
}

TEST_CASE("eval cli: ablation and compressor tables list untrained variants with their command",
          "[cli][eval]") {
  const TinyEval& e = tinyEval();
  const auto a = runCommand(e.base("--table ablations --repeats 1 --max-texts 6"));
  INFO(a.output);
  REQUIRE(a.exit_code == 0);
  CHECK(a.output.find("X-MoGen (full)") != std::string::npos);
  CHECK(a.output.find("MARDM-like baseline") != std::string::npos);
  CHECK(a.output.find("not trained: xmogen train all --variant no_words --from") !=
        std::string::npos);
  const auto c = runCommand(e.base("--table compressors --repeats 1 --max-texts 6"));
  INFO(c.output);
  REQUIRE(c.exit_code == 0);
  CHECK(c.output.find("AE (model)") != std::string::npos);
  CHECK(c.output.find("--variant ae_rvq") != std::string::npos);
}

TEST_CASE("eval cli: trained variants get their rows in the ablation and compressor tables",
          "[cli][eval]") {
  const TinyEval& e = tinyEval();
  const fs::path variants = e.root / "variants";
  for (const char* v : {"no_words", "ae_vq"}) {
    const auto t = runCommand(xmogenExe() + " train all --config tiny --steps 20 --threads 1" +
                              " --variant " + v + " --from " + e.bundle.string() + " --data " +
                              e.zoo.string() + " --out " + (variants / v).string());
    INFO(t.output);
    REQUIRE(t.exit_code == 0);
  }
  const fs::path json = e.root / "ablations.json";
  const auto a = runCommand(e.base("--table ablations --repeats 2 --max-texts 8 --variants " +
                                   variants.string() + " --json " + json.string()));
  INFO(a.output);
  REQUIRE(a.exit_code == 0);
  const nlohmann::json j = readJson(json);
  bool found = false;
  for (const auto& row : j["rows"]) {
    if (row["name"] != "w/o word features W") continue;
    found = true;
    CHECK(row["metrics"]["top3"]["n"] == 2);
    CHECK(row["metrics"]["fid"]["mean"].get<double>() > 0);
    CHECK_FALSE(row.contains("note"));
  }
  CHECK(found);
  // Scored on its own with --model, an ablation's bundle is named by its table label, not as
  // X-MoGen (a MARDM-like baseline would otherwise be printed as the model it is compared with).
  const fs::path alone = e.root / "no_words_alone.json";
  const auto g = runCommand(
      e.base(variants / "no_words", "--repeats 1 --max-texts 6 --json " + alone.string()));
  INFO(g.output);
  REQUIRE(g.exit_code == 0);
  CHECK(readJson(alone)["rows"][1]["name"] == "w/o word features W");
  const fs::path cj = e.root / "compressors.json";
  const auto c = runCommand(e.base("--table compressors --repeats 1 --max-texts 8 --variants " +
                                   variants.string() + " --json " + cj.string()));
  INFO(c.output);
  REQUIRE(c.exit_code == 0);
  const nlohmann::json k = readJson(cj);
  REQUIRE(k["rows"].size() == 6);  // Real, AE, AE decoded as generated, VQ, FSQ, RVQ
  CHECK(k["rows"][3]["name"] == "VQ");
  CHECK(k["rows"][3]["metrics"]["mme"]["mean"].get<double>() > 0);
  CHECK(k["rows"][4].contains("note"));  // FSQ not trained
  // Decoded as generation decodes, the AE's positions carry the species' skeleton exactly, so
  // the row's bone error is the reference's own (none), where the raw decode's is the AE's.
  const auto& raw = k["rows"][1];
  const auto& as_generated = k["rows"][2];
  CHECK(as_generated["name"] == "AE (model), decoded as generated");
  CHECK(raw["metrics"]["mme"]["mean"].get<double>() > 1e-3);
  CHECK(as_generated["metrics"]["mme"]["mean"].get<double>() < 1e-4);
  CHECK(as_generated["metrics"]["fid"]["mean"].get<double>() > 0);
}

TEST_CASE("eval cli: bad options are refused before any work, nothing written", "[cli][eval]") {
  const TinyEval& e = tinyEval();
  const fs::path json = e.root / "never.json";
  const auto bad_table = runCommand(e.base("--table nope --json " + json.string()));
  CHECK(bad_table.exit_code != 0);
  CHECK(bad_table.output.find("expected generation, compressors or ablations") !=
        std::string::npos);
  const auto bad_split = runCommand(e.base("--split train"));
  CHECK(bad_split.exit_code != 0);
  CHECK(bad_split.output.find("test, test_unseen or val") != std::string::npos);
  const auto bad_json = runCommand(e.base("--json out.txt"));
  CHECK(bad_json.exit_code != 0);
  const auto no_evaluator =
      runCommand(xmogenExe() + " eval --data " + e.zoo.string() + " --model " + e.bundle.string() +
                 " --evaluator " + (e.root / "missing").string() + " --json " + json.string());
  CHECK(no_evaluator.exit_code == 1);
  CHECK(no_evaluator.output.find("missing") != std::string::npos);
  const auto repeats = runCommand(e.base("--repeats 0"));
  CHECK(repeats.exit_code != 0);
  // eval writes no motion: --out and --fps are not its options (they were once silently ignored).
  for (const char* option : {"--out x.glb", "--fps 7"}) {
    const auto r = runCommand(e.base(std::string(option) + " --json " + json.string()));
    INFO(option << ": " << r.output);
    CHECK(r.exit_code == 2);
  }
  CHECK_FALSE(fs::exists(json));
}

TEST_CASE("eval cli: the default bundles are the resource folder's, wherever eval runs from",
          "[cli][eval]") {
  const TinyEval& e = tinyEval();
  // A resource folder whose shipped bundles are the tiny ones; run from elsewhere, no --model or
  // --evaluator: both are found through XMOGEN_RESOURCE_DIR, as generate finds its model.
  const fs::path resources = e.root / "resources", elsewhere = e.root / "elsewhere";
  fs::create_directories(resources / "models");
  fs::create_directories(elsewhere);
  fs::create_symlink(xmogen::resourceDir() / "species.json", resources / "species.json");
  fs::create_directory_symlink(e.bundle, resources / "models" / "default");
  fs::create_directory_symlink(e.evaluator, resources / "models" / "evaluator");
  const fs::path json = e.root / "defaults.json";
  const auto r =
      runCommand("cd " + elsewhere.string() + " && XMOGEN_RESOURCE_DIR=" + resources.string() +
                 " " + xmogenExe() + " eval --data " + e.zoo.string() +
                 " --threads 1 --repeats 1 --max-texts 4 --json " + json.string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json table = readJson(json);
  CHECK(table["info"]["model"].get<std::string>() == (resources / "models" / "default").string());
  CHECK(table["info"]["evaluator"].get<std::string>() ==
        (resources / "models" / "evaluator").string());
}

#endif
