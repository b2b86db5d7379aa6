// xmogen data synth / data stats end to end: layout, determinism, interrupted runs.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <set>
#include <thread>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/dataset.h"
#include "run_command.h"
#include "test_paths.h"

namespace fs = std::filesystem;
using xmogen::test::runCommand;
using xmogen::test::xmogenExe;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("xmogen_synth_test_" + name);
  fs::remove_all(p);
  return p;
}

// Every file under `dir` as relative path -> bytes.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file())
      files[fs::relative(e.path(), dir).string()] = xmogen::readFile(e.path());
  return files;
}

}  // namespace

TEST_CASE("data synth writes the DESIGN layout with splits and 5 unseen species", "[synth]") {
  const fs::path out = scratch("layout");
  const auto r = runCommand(xmogenExe() + " data synth --out " + out.string() +
                            " --clips 150 --seed 4 --jobs 2");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const xmogen::Dataset d = xmogen::Dataset::open(out);
  REQUIRE(d.clips().size() == 150);
  size_t split_total = 0;
  for (const char* s : xmogen::kSplitNames) split_total += d.split(s).size();
  CHECK(split_total == 150);
  CHECK(d.split("train").size() > 80);
  CHECK_FALSE(d.split("test_unseen").empty());
  // Held-out species never appear in train/val/test.
  std::set<std::string> unseen_species, seen_species;
  std::map<std::string, std::string> species_of;
  for (const auto& m : d.clips()) species_of[m.id] = m.species;
  for (const auto& id : d.split("test_unseen")) unseen_species.insert(species_of[id]);
  for (const char* s : {"train", "val", "test"})
    for (const auto& id : d.split(s)) seen_species.insert(species_of[id]);
  for (const auto& u : unseen_species) CHECK(seen_species.count(u) == 0);
  CHECK(unseen_species.size() <= 5);
  const auto clip = d.readClip(d.clips()[0].id);
  CHECK(clip.frames == d.clips()[0].frames);
  const auto caps = d.readCaptions(d.clips()[0].id);
  CHECK(caps.size() >= 2);
  CHECK(caps[0].start_s == 0);
  const auto stats = d.readStats();
  CHECK(stats.std[0] > 0);
  const auto s = runCommand(xmogenExe() + " data stats " + out.string());
  CHECK(s.exit_code == 0);
  CHECK(s.output.find("150 clips") != std::string::npos);
  CHECK(s.output.find("clip length") != std::string::npos);
  CHECK(s.output.find("feature statistics") != std::string::npos);
  // An existing dataset is not replaced without --force.
  const auto again = runCommand(xmogenExe() + " data synth --out " + out.string() + " --clips 5");
  CHECK(again.exit_code == 1);
  CHECK(again.output.find("already exists") != std::string::npos);
}

TEST_CASE("data synth: the same seed writes byte-identical files for any --jobs", "[synth]") {
  const fs::path a = scratch("det_a"), b = scratch("det_b"), c = scratch("det_c");
  REQUIRE(
      runCommand(xmogenExe() + " data synth --out " + a.string() + " --clips 60 --seed 9 --jobs 1")
          .exit_code == 0);
  REQUIRE(
      runCommand(xmogenExe() + " data synth --out " + b.string() + " --clips 60 --seed 9 --jobs 2")
          .exit_code == 0);
  REQUIRE(runCommand(xmogenExe() + " data synth --out " + c.string() + " --clips 60 --seed 10")
              .exit_code == 0);
  const auto sa = snapshot(a), sb = snapshot(b), sc = snapshot(c);
  CHECK(sa.size() == 60 * 2 + 4 + 1 + 1 + 2);
  CHECK(sa == sb);
  CHECK(sa.at("joints/000003.npy") != sc.at("joints/000003.npy"));
}

TEST_CASE("data synth: an interrupted run leaves no dataset under the target name", "[synth]") {
  const fs::path out = scratch("killed");
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::execl(xmogenExe().c_str(), "xmogen", "data", "synth", "--out", out.c_str(), "--clips",
            "200000", "--jobs", "1", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Kill once the run has started writing (its partial folder exists), however loaded the
  // machine is: a fixed delay was not enough with a dozen compilers on two cores.
  const auto partialExists = [&] {
    for (const auto& e : fs::directory_iterator(out.parent_path()))
      if (e.path().filename().string().rfind(out.filename().string() + ".partial-", 0) == 0)
        return true;
    return false;
  };
  for (int i = 0; i < 600 && !partialExists(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  CHECK(WIFSIGNALED(status));
  CHECK_FALSE(fs::exists(out));
  // Only a clearly named partial folder remains (which proves the run had started writing).
  bool saw_partial = false;
  for (const auto& e : fs::directory_iterator(out.parent_path())) {
    const std::string name = e.path().filename().string();
    if (name.rfind(out.filename().string(), 0) == 0) {
      CHECK(name.find(".partial-") != std::string::npos);
      saw_partial = true;
      fs::remove_all(e.path());
    }
  }
  CHECK(saw_partial);
}
