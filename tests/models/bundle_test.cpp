#include "models/bundle.h"

#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "models/tensor_file.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

struct SmallNet : torch::nn::Module {
  explicit SmallNet(int hidden = 8) {
    fc1 = register_module("fc1", torch::nn::Linear(4, hidden));
    norm = register_module("norm", torch::nn::BatchNorm1d(hidden));
    fc2 = register_module("fc2", torch::nn::Linear(hidden, 2));
  }
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};
  torch::nn::BatchNorm1d norm{nullptr};
};

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("xmogen_bundle_test_" + name);
  fs::remove_all(d);
  return d;
}

// A bundle with two parts: the net ("gen") and a tensor map of several dtypes ("extra").
void writeBundle(const fs::path& dir, SmallNet& net) {
  BundleWriter w(dir);
  w.setCreatedBy("xmogen train gen --steps 3", 7, "abc123");
  w.setConfig(builtinModelConfig("tiny"));
  w.setVocabulary({{"words", {"<pad>", "<unk>", "walk"}}});
  w.setSpecies({{"species", {{{"id", "dog"}}}}});
  FeatureStats stats;
  for (size_t i = 0; i < stats.mean.size(); ++i) {
    stats.mean[i] = 0.01f * float(i);
    stats.std[i] = 1.0f + float(i);
  }
  w.setStats(stats);
  w.addModule("gen", net);
  w.addPart("extra", {{"ids", torch::arange(5, torch::kInt64)},
                      {"mask", torch::tensor({true, false, true})},
                      {"d", torch::randn({2, 2}, torch::kFloat64)}});
  w.commit();
}

std::string openError(const fs::path& dir) {
  try {
    Bundle::open(dir);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("bundle: write, reopen, load back bit-identical, manifest holds the metadata",
          "[bundle]") {
  torch::manual_seed(1);
  SmallNet net;
  net.norm->running_mean.uniform_();  // buffers travel too
  const fs::path dir = freshDir("roundtrip");
  writeBundle(dir, net);
  CHECK_FALSE(fs::exists(dir.string() + ".partial-" + std::to_string(::getpid())));

  const Bundle b = Bundle::open(dir);
  CHECK(b.formatVersion() == kBundleFormatVersion);
  CHECK(b.configName() == "tiny");
  CHECK(b.manifest()["created_by"]["seed"] == 7);
  CHECK(b.manifest()["created_by"]["git_commit"] == "abc123");
  CHECK(b.vocabulary()["words"][2] == "walk");
  CHECK(b.species()["species"][0]["id"] == "dog");
  CHECK(b.stats().std[3] == 4.0f);
  CHECK(b.parts() == std::vector<std::string>{"extra", "gen"});
  CHECK(b.manifest()["files"]["gen.safetensors"]["tensors"]["fc1.weight"]["shape"] ==
        nlohmann::json::array({8, 4}));

  torch::manual_seed(2);
  SmallNet other;
  b.loadInto("gen", other);
  const TensorMap a = moduleTensors(net), c = moduleTensors(other);
  REQUIRE(a.size() == c.size());
  for (const auto& [name, t] : a) CHECK(torch::equal(t, c.at(name)));
  const TensorMap extra = b.tensors("extra");
  CHECK(extra.at("ids").dtype() == torch::kInt64);
  CHECK(torch::equal(extra.at("ids"), torch::arange(5, torch::kInt64)));
  CHECK(extra.at("mask").dtype() == torch::kBool);
  CHECK_THROWS_WITH(b.tensors("ae"), Catch::Contains("no part 'ae'"));

  // Committing again replaces the bundle as a whole.
  SmallNet bigger(16);
  BundleWriter w(dir);
  w.addModule("gen", bigger);
  w.commit();
  const Bundle b2 = Bundle::open(dir);
  CHECK(b2.parts() == std::vector<std::string>{"gen"});
  fs::remove_all(dir);
}

TEST_CASE(
    "bundle: a changed byte, a missing tensor, a wrong shape, a newer format each fail "
    "saying which",
    "[bundle]") {
  SmallNet net;
  const fs::path dir = freshDir("broken");
  writeBundle(dir, net);

  SECTION("changed byte") {
    std::string bytes = readFile(dir / "gen.safetensors");
    bytes[bytes.size() - 3] ^= 0x01;
    { std::ofstream(dir / "gen.safetensors", std::ios::binary) << bytes; }
    CHECK_THAT(openError(dir), Catch::Contains("tensor file gen.safetensors changed: sha256") &&
                                   Catch::Contains("expected"));
  }
  SECTION("missing file") {
    fs::remove(dir / "extra.safetensors");
    CHECK_THAT(openError(dir), Catch::Contains("extra.safetensors") && Catch::Contains("missing"));
  }
  SECTION("newer format version") {
    auto m = nlohmann::json::parse(readFile(dir / "manifest.json"));
    m["format_version"] = kBundleFormatVersion + 1;
    writeFileAtomically(dir / "manifest.json", m.dump());
    CHECK_THAT(
        openError(dir),
        Catch::Contains("bundle format " + std::to_string(kBundleFormatVersion + 1) +
                        " is newer than this build's " + std::to_string(kBundleFormatVersion)));
  }
  SECTION("missing tensor") {
    // A valid bundle whose gen part lacks fc2.bias: open succeeds, loadInto names the tensor.
    TensorMap t = moduleTensors(net);
    t.erase("fc2.bias");
    BundleWriter w(dir);
    w.addPart("gen", t);
    w.commit();
    SmallNet target;
    CHECK_THROWS_WITH(Bundle::open(dir).loadInto("gen", target),
                      Catch::Contains("gen.safetensors") &&
                          Catch::Contains("tensor 'fc2.bias' is missing") &&
                          Catch::Contains("[2]"));
  }
  SECTION("wrong shape") {
    SmallNet target(16);
    const auto before = moduleTensors(target).at("fc1.weight").clone();
    CHECK_THROWS_WITH(Bundle::open(dir).loadInto("gen", target),
                      Catch::Contains("gen.safetensors") && Catch::Contains("'fc1.weight'") &&
                          Catch::Contains("[8, 4]") && Catch::Contains("[16, 4]"));
    // A refused load leaves the module untouched.
    CHECK(torch::equal(before, moduleTensors(target).at("fc1.weight")));
  }
  SECTION("extra tensor") {
    TensorMap t = moduleTensors(net);
    t["head.weight"] = torch::zeros({3});
    BundleWriter w(dir);
    w.addPart("gen", t);
    w.commit();
    SmallNet target;
    CHECK_THROWS_WITH(Bundle::open(dir).loadInto("gen", target),
                      Catch::Contains("'head.weight'") && Catch::Contains("not part of the model"));
  }
  SECTION("not a bundle") {
    fs::remove(dir / "manifest.json");
    CHECK_THAT(openError(dir), Catch::Contains("no manifest.json"));
  }
  fs::remove_all(dir);
}

TEST_CASE("bundle: a module round-trips through one safetensors file, bad dtypes are refused",
          "[bundle]") {
  torch::manual_seed(4);
  SmallNet net, other;
  const fs::path path = fs::temp_directory_path() / "xmogen_bundle_test_module.safetensors";
  saveModule(path, net);
  loadModule(path, other);
  for (const auto& [name, t] : moduleTensors(net))
    CHECK(torch::equal(t, moduleTensors(other).at(name)));
  SmallNet wide(16);
  CHECK_THROWS_WITH(
      loadModule(path, wide),
      Catch::Contains("xmogen_bundle_test_module.safetensors") && Catch::Contains("'fc1.weight'"));
  CHECK_THROWS_WITH(encodeTensors({{"h", torch::zeros({2}, torch::kFloat16)}}),
                    Catch::Contains("tensor 'h'") && Catch::Contains("cannot be stored"));
  fs::remove(path);
}
