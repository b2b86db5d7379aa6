// xmogen data import / data merge end to end on the real BVH files in ../shared: the MANN dog
// and CMU (cgspeed) with captions from the CMU index, then merged with one unseen species.
#include <filesystem>
#include <set>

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
  const fs::path p = fs::temp_directory_path() / ("xmogen_import_cli_" + name);
  fs::remove_all(p);
  return p;
}

}  // namespace

TEST_CASE("data import bvh + data merge on the real dog and CMU files", "[import][merge]") {
  const fs::path dogs = xmogen::test::sharedPath("realdata/animals/dog_mann_bvh");
  const fs::path cmu = xmogen::test::sharedPath("realdata/human/cmu_bvh_cgspeed");
  const fs::path index = xmogen::test::sharedPath("realdata/human/cmu_index/cmu_data.csv");
  if (dogs.empty() || cmu.empty() || index.empty()) return;
  const fs::path root = scratch("real");
  const fs::path dog_out = root / "dogs", cmu_out = root / "cmu", merged = root / "merged";

  const auto d = runCommand(xmogenExe() + " data import --format bvh " + dogs.string() +
                            " --species dog_labrador --out " + dog_out.string());
  INFO(d.output);
  REQUIRE(d.exit_code == 0);
  const xmogen::Dataset dog_set = xmogen::Dataset::open(dog_out);
  size_t bvh_files = 0;
  for (const auto& e : fs::directory_iterator(dogs)) bvh_files += e.path().extension() == ".bvh";
  CHECK(dog_set.clips().size() == bvh_files);
  CHECK(dog_set.species().size() == 1);
  CHECK(dog_set.clips()[0].species == "dog_labrador");
  CHECK(dog_set.readClip(dog_set.clips()[0].id).frames > 20);
  CHECK(dog_set.readStats().std[3] > 0);

  const auto c = runCommand(xmogenExe() + " data import --format bvh " + cmu.string() +
                            " --captions " + index.string() + " --out " + cmu_out.string());
  INFO(c.output);
  REQUIRE(c.exit_code == 0);
  const xmogen::Dataset cmu_set = xmogen::Dataset::open(cmu_out);
  REQUIRE(cmu_set.clips().size() >= 1);
  CHECK(cmu_set.clips()[0].species == "human_adult_man");
  bool found_01_01 = false;
  for (const auto& m : cmu_set.clips()) {
    const auto caps = cmu_set.readCaptions(m.id);
    INFO(m.id);
    CHECK(caps.size() == 1);  // every CMU trial here is in the index
    if (m.id == "01_01") {
      found_01_01 = true;
      REQUIRE(caps.size() == 1);
      CHECK(caps[0].text == "playground - forward jumps, turn around");
    }
  }
  CHECK(found_01_01);

  const auto m = runCommand(xmogenExe() + " data merge " + dog_out.string() + " " +
                            cmu_out.string() + " --out " + merged.string() + " --unseen 1");
  INFO(m.output);
  REQUIRE(m.exit_code == 0);
  const xmogen::Dataset all = xmogen::Dataset::open(merged);
  CHECK(all.clips().size() == dog_set.clips().size() + cmu_set.clips().size());
  CHECK(all.species().size() == 2);
  // The only non-human species is the one held out.
  CHECK(all.split("test_unseen").size() == dog_set.clips().size());
  for (const std::string& id : all.split("test_unseen")) CHECK(id.rfind("dogs_", 0) == 0);
  CHECK_FALSE(all.split("train").empty());
  CHECK(all.readCaptions("cmu_01_01").at(0).text == "playground - forward jumps, turn around");
  CHECK(all.readStats().std[3] > 0);
}

TEST_CASE("data import reports files it cannot import and skips them", "[import]") {
  const fs::path cmu = xmogen::test::sharedPath("realdata/human/cmu_bvh_cgspeed/01_01.bvh");
  if (cmu.empty()) return;
  const fs::path src = scratch("mixed_src"), out = scratch("mixed_out");
  fs::create_directories(src);
  fs::copy_file(cmu, src / "01_01.bvh");
  xmogen::writeFileAtomically(src / "broken.bvh", "HIERARCHY\nROOT Hips\n{\n");
  const auto r = runCommand(xmogenExe() + " data import --format bvh " + src.string() + " --out " +
                            out.string());
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("skipped " + (src / "broken.bvh").string()) != std::string::npos);
  CHECK(xmogen::Dataset::open(out).clips().size() == 1);
  // --strict fails on it; a folder of nothing importable fails too, writing nothing.
  const auto strict = runCommand(xmogenExe() + " data import --format bvh " + src.string() +
                                 " --out " + out.string() + " --strict --force");
  CHECK(strict.exit_code == 1);
  CHECK(strict.output.find("broken.bvh") != std::string::npos);
  fs::remove(src / "01_01.bvh");
  const fs::path none = scratch("none_out");
  const auto n = runCommand(xmogenExe() + " data import --format bvh " + src.string() + " --out " +
                            none.string());
  CHECK(n.exit_code == 1);
  CHECK(n.output.find("no clip could be imported") != std::string::npos);
  CHECK_FALSE(fs::exists(none));
  // Usage errors exit 2.
  CHECK(runCommand(xmogenExe() + " data import --format fbx " + src.string() + " --out " +
                   none.string())
            .exit_code == 2);
  CHECK(runCommand(xmogenExe() + " data merge --out " + none.string() + " --unseen 1").exit_code ==
        2);
  const auto units = runCommand(xmogenExe() + " data import --format bvh " + src.string() +
                                " --out " + none.string() + " --units furlong");
  CHECK(units.exit_code == 2);
  CHECK(units.output.find("--units expects") != std::string::npos);
}

TEST_CASE("data import: file names that give one id get distinct ids, a one-frame clip is skipped",
          "[import]") {
  const fs::path cmu = xmogen::test::sharedPath("realdata/human/cmu_bvh_cgspeed/01_01.bvh");
  if (cmu.empty()) return;
  const fs::path src = scratch("ids_src"), out = scratch("ids_out");
  fs::create_directories(src);
  for (const char* name : {"walk 1.bvh", "walk_1.bvh", "walk_1_2.bvh"})
    fs::copy_file(cmu, src / name);
  // The same rig with its first frame only: one frame at 20 fps, nothing to learn from.
  const std::string text = xmogen::readFile(cmu);
  const size_t frames = text.find("Frames:");
  const size_t time = text.find("Frame Time:");
  REQUIRE(frames != std::string::npos);
  REQUIRE(time != std::string::npos);
  const size_t first = text.find('\n', time) + 1;
  const size_t second = text.find('\n', first) + 1;
  std::string one = text.substr(0, frames) + "Frames: 1\n" + text.substr(time, first - time) +
                    text.substr(first, second - first);
  xmogen::writeFileAtomically(src / "still.bvh", one);
  const auto r = runCommand(xmogenExe() + " data import --format bvh " + src.string() + " --out " +
                            out.string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("skipped " + (src / "still.bvh").string()) != std::string::npos);
  CHECK(r.output.find("at least 2") != std::string::npos);
  const xmogen::Dataset d = xmogen::Dataset::open(out);
  std::set<std::string> ids;
  for (const xmogen::ClipMeta& m : d.clips()) ids.insert(m.id);
  CHECK(d.clips().size() == 3);
  CHECK(ids.size() == 3);  // three clips, three ids, three joint files
  size_t listed = 0;
  for (const char* split : {"train", "val", "test"}) listed += d.split(split).size();
  CHECK(listed == 3);
  for (const std::string& id : ids) CHECK(fs::exists(out / "joints" / (id + ".npy")));
}

TEST_CASE("data import humanml3d on the real folder uses its split files", "[import]") {
  const fs::path src = xmogen::test::sharedPath("realdata/human/humanml3d");
  if (src.empty()) return;
  const fs::path out = scratch("hml");
  const auto r = runCommand(xmogenExe() + " data import --format humanml3d " + src.string() +
                            " --out " + out.string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const xmogen::Dataset d = xmogen::Dataset::open(out);
  size_t npy = 0;
  for (const auto& e : fs::directory_iterator(src / "new_joints"))
    npy += e.path().extension() == ".npy";
  REQUIRE(d.clips().size() == npy);
  // 012314 is listed in the source's train.txt.
  if (npy == 1 && d.clips()[0].id == "012314")
    CHECK(d.split("train") == std::vector<std::string>{"012314"});
  CHECK(d.clips()[0].source == "humanml3d");
  // --species picks another human build; an unknown one is refused with suggestions.
  const auto w = runCommand(xmogenExe() + " data import --format humanml3d " + src.string() +
                            " --out " + out.string() + " --force --species human_adult_woman");
  CHECK(w.exit_code == 0);
  CHECK(xmogen::Dataset::open(out).clips()[0].species == "human_adult_woman");
  const auto bad = runCommand(xmogenExe() + " data import --format humanml3d " + src.string() +
                              " --out " + scratch("hml_bad").string() + " --species humna");
  CHECK(bad.exit_code == 1);
  CHECK(bad.output.find("humna") != std::string::npos);
  const auto quad = runCommand(xmogenExe() + " data import --format humanml3d " + src.string() +
                               " --out " + scratch("hml_quad").string() + " --species tiger");
  CHECK(quad.exit_code == 1);
  CHECK(quad.output.find("biped") != std::string::npos);
  // Options that do not apply to the format are usage errors.
  CHECK(runCommand(xmogenExe() + " data import --format humanml3d " + src.string() + " --out " +
                   scratch("hml_fps").string() + " --fps 30")
            .exit_code == 2);
}
