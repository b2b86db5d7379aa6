// `xmogen train` and `xmogen bench train` as a user meets them: help, usage errors (exit 2) and
// refusals (exit 1) that write nothing. Training itself is tested in
// tests/models/stage_training_test.cpp.
#include <unistd.h>

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "core/atomic_file.h"
#include "run_command.h"
#include "test_paths.h"

namespace fs = std::filesystem;
using xmogen::test::runCommand;
using xmogen::test::xmogenExe;

namespace {

fs::path scratch(const std::string& name) {
  return xmogen::test::freshTempPath("train_cli_" + name);
}

}  // namespace

TEST_CASE("train cli: help names every stage and option", "[cli][train]") {
  const auto help = runCommand(xmogenExe() + " train --help");
  CHECK(help.exit_code == 0);
  for (const char* word : {"usage: xmogen train", "textenc", "cgae", "mcm", "gen", "all", "--data",
                           "--config", "--out", "--steps", "--resume", "--threads", "--seed"})
    CHECK(help.output.find(word) != std::string::npos);
  const auto bench = runCommand(xmogenExe() + " bench train --help");
  CHECK(bench.exit_code == 0);
  CHECK(bench.output.find("samples per second") != std::string::npos);
  CHECK(runCommand(xmogenExe() + " --help").output.find("bench train") != std::string::npos);
}

TEST_CASE("train cli: usage errors exit 2 and name the problem", "[cli][train]") {
  const fs::path out = scratch("usage");
  const auto unknown = runCommand(xmogenExe() + " train decoder --data /tmp --out " + out.string());
  CHECK(unknown.exit_code == 2);
  CHECK(unknown.output.find("unknown stage 'decoder'") != std::string::npos);
  const auto zero =
      runCommand(xmogenExe() + " train ae --data /tmp --steps 0 --out " + out.string());
  CHECK(zero.exit_code == 2);
  CHECK(zero.output.find("--steps must be between 1") != std::string::npos);
  const auto no_data = runCommand(xmogenExe() + " train ae --out " + out.string());
  CHECK(no_data.exit_code == 2);
  CHECK(no_data.output.find("--data") != std::string::npos);
  const auto no_stage = runCommand(xmogenExe() + " train --data /tmp --out " + out.string());
  CHECK(no_stage.exit_code == 2);
  const auto bench = runCommand(xmogenExe() + " bench train --stage decoder");
  CHECK(bench.exit_code == 2);
  CHECK_FALSE(fs::exists(out));
}

#if XMOGEN_HAVE_TORCH
TEST_CASE("train cli: a missing dataset or an unknown config exits 1 and writes nothing",
          "[cli][train]") {
  const fs::path out = scratch("refuse");
  const fs::path runs = out.string() + ".runs";
  const auto missing = runCommand(xmogenExe() + " train ae --config tiny --data " +
                                  (out / "no_such_dataset").string() + " --out " + out.string());
  CHECK(missing.exit_code == 1);
  CHECK(missing.output.find("no_such_dataset") != std::string::npos);
  const auto config =
      runCommand(xmogenExe() + " train all --config huge --data /tmp --out " + out.string());
  CHECK(config.exit_code == 1);
  CHECK(config.output.find("huge") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  CHECK_FALSE(fs::exists(runs));
}

// A dataset of one species (an import of CMU, HumanML3D) cannot teach the species prior, whose
// kernel is chosen by leaving one species out: a refusal that says why and what to do, not the
// library's assertion with a stack trace.
TEST_CASE("train cli: cgae on a one-species dataset exits 1 and says what to do", "[cli][train]") {
  const fs::path dir = scratch("one_species");
  fs::create_directories(dir);
  const std::string zoo = (dir / "zoo").string(), bundle = (dir / "model").string();
  REQUIRE(runCommand(xmogenExe() + " data synth --out " + zoo +
                     " --clips 20 --seed 3 --species human_adult_man")
              .exit_code == 0);
  for (const std::string& verb :
       {" train cgae --out " + bundle, std::string(" bench train --stage cgae")}) {
    const auto r = runCommand(xmogenExe() + verb + " --data " + zoo + " --config tiny --threads 1");
    INFO(verb << "\n" << r.output);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find("needs at least 2 species") != std::string::npos);
    CHECK(r.output.find("human_adult_man") != std::string::npos);
    CHECK(r.output.find("--init") != std::string::npos);
    CHECK(r.output.find("TORCH_CHECK") == std::string::npos);
  }
  CHECK_FALSE(fs::exists(bundle));
  fs::remove_all(dir);
}

// Stages that need none of each other's parts may train at once into one bundle (the recipe of
// the shipped model runs textenc beside ae): each re-reads the bundle under a lock when it writes,
// so the one that finishes last keeps the other's part instead of writing back the empty bundle
// it started from. Both runs train for a few seconds, so they overlap.
TEST_CASE("train cli: two stages trained at once into one bundle keep both parts", "[cli][train]") {
  const fs::path dir = scratch("parallel");
  fs::create_directories(dir);
  const std::string zoo = (dir / "zoo").string(), bundle = (dir / "model").string();
  REQUIRE(
      runCommand(xmogenExe() + " data synth --out " + zoo + " --clips 120 --seed 3").exit_code ==
      0);
  const std::string common = " --data " + zoo + " --out " + bundle + " --config tiny --threads 1";
  const auto both =
      runCommand("(" + xmogenExe() + " train cgae --steps 200" + common + " & " + xmogenExe() +
                 " train ae --steps 60" + common + " & wait %1 && wait %2)");
  INFO(both.output);
  REQUIRE(both.exit_code == 0);
  const std::string manifest = xmogen::readFile(fs::path(bundle) / "manifest.json");
  CHECK(manifest.find("\"cgae.safetensors\"") != std::string::npos);
  CHECK(manifest.find("\"ae.safetensors\"") != std::string::npos);
  CHECK(fs::exists(fs::path(bundle) / "cgae.safetensors"));
  CHECK(fs::exists(fs::path(bundle) / "ae.safetensors"));
  // mcm, which needs ae, trains on the merged bundle.
  CHECK(runCommand(xmogenExe() + " train mcm --steps 5" + common).exit_code == 0);
  fs::remove_all(dir);
}
#endif

#if !XMOGEN_HAVE_TORCH
TEST_CASE("model verbs: a build without LibTorch says so and exits 1", "[cli][train]") {
  for (const char* verb :
       {" train ae --data /tmp --out /tmp/x", " generate hi --out /tmp/x.npy", " bench generate"}) {
    const auto r = runCommand(xmogenExe() + verb);
    INFO(verb << ": " << r.output);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find("without LibTorch") != std::string::npos);
  }
}
#endif
