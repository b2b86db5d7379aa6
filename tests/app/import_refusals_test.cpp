// What `convert`, `data import` and `data merge` refuse, end to end: values a float32 clip cannot
// hold, an --out that would replace the source, captions that are not UTF-8 text, source frame
// rates out of range; and `convert --mapping` for a rig the built-in tables miss. Each refusal
// exits non-zero, names the file and the problem, and writes or deletes nothing. The inputs are
// made here (a zoo clip, exported as BVH by the CLI), so no real data is needed.
#include <cmath>
#include <filesystem>
#include <regex>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/clip_io.h"
#include "core/dataset.h"
#include "core/npy.h"
#include "core/zoo.h"
#include "run_command.h"
#include "test_paths.h"

namespace fs = std::filesystem;
using xmogen::test::runCommand;
using xmogen::test::xmogenExe;

namespace {

xmogen::MotionClip manClip(uint64_t index) {
  return xmogen::makeZooClip(xmogen::builtinSpecies().at("human_adult_man"), 3, index).motion;
}

// A BVH of a man's zoo clip written by `xmogen convert` (our joint names), at `path`.
void writeManBvh(const fs::path& path, uint64_t index) {
  const fs::path npy = path.parent_path() / (path.stem().string() + "_src.npy");
  xmogen::writeClipNpy(npy, manClip(index));
  const auto r = runCommand(xmogenExe() + " convert " + npy.string() + " " + path.string() +
                            " --species human_adult_man");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  fs::remove(npy);
}

// A mapping JSON from our joint names to `prefix` + our names (data import has no table for the
// names our own exporter writes).
fs::path writeMapping(const fs::path& path, const std::string& prefix) {
  std::string json = "{\"body_plan\": \"biped\", \"joints\": {";
  for (int j = 0; j < xmogen::kNumJoints; ++j)
    json += std::string(j ? ", " : "") + "\"" + xmogen::jointName(j) + "\": \"" + prefix +
            xmogen::jointName(j) + "\"";
  xmogen::writeFileAtomically(path, json + "}}");
  return path;
}

// `text` with the first number of motion line `frame` (the root's Xposition) replaced.
std::string withRootX(const std::string& text, int frame, const std::string& value) {
  size_t at = text.find('\n', text.find("Frame Time:")) + 1;
  for (int f = 0; f < frame; ++f) at = text.find('\n', at) + 1;
  const size_t end = text.find(' ', at);
  return text.substr(0, at) + value + text.substr(end);
}

// A humanml3d-layout source folder with `clips` man clips (new_joints/ID.npy, texts/ID.txt).
void writeHumanMl3dSource(const fs::path& src, int clips) {
  fs::create_directories(src / "new_joints");
  fs::create_directories(src / "texts");
  for (int i = 0; i < clips; ++i) {
    const std::string id = "00000" + std::to_string(i);
    xmogen::writeClipNpy(src / "new_joints" / (id + ".npy"), manClip(i));
    xmogen::writeFileAtomically(src / "texts" / (id + ".txt"), "a man moves#a/DET#0#0\n");
  }
}

size_t fileCount(const fs::path& dir) {
  size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) n += e.is_regular_file();
  return n;
}

}  // namespace

TEST_CASE("convert and data import refuse values beyond float32, writing nothing", "[import]") {
  const fs::path dir = xmogen::test::freshTempPath("float_range");
  fs::create_directories(dir);
  // A float64 .npy value of 1e300 was written to a BVH as -nan, exit 0.
  std::vector<float> f = manClip(0).xyz;
  std::vector<double> d(f.begin(), f.end());
  d[7] = 1e300;
  const int64_t frames = static_cast<int64_t>(f.size() / (xmogen::kNumJoints * 3));
  xmogen::writeNpyFloat64(dir / "f8_big.npy", {frames, xmogen::kNumJoints, 3}, d.data());
  auto r = runCommand(xmogenExe() + " convert " + (dir / "f8_big.npy").string() + " " +
                      (dir / "v.bvh").string() + " --species human_adult_man");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("f8_big.npy") && Catch::Contains("(0, 2, 1)") &&
                           Catch::Contains("float32"));
  CHECK_FALSE(fs::exists(dir / "v.bvh"));

  // A root position of 1e300 gave inf in the .npy; an OFFSET of 1e300 gave NaN.
  writeManBvh(dir / "man.bvh", 0);
  const std::string good = xmogen::readFile(dir / "man.bvh");
  xmogen::writeFileAtomically(dir / "pos_huge.bvh", withRootX(good, 1, "1e300"));
  std::string offset = good;
  const size_t joint = offset.find("OFFSET", offset.find("JOINT"));
  offset.replace(joint, offset.find('\n', joint) - joint, "OFFSET 0 1e300 0");
  xmogen::writeFileAtomically(dir / "offset_huge.bvh", offset);
  for (const char* name : {"pos_huge.bvh", "offset_huge.bvh"}) {
    INFO(name);
    r = runCommand(xmogenExe() + " convert " + (dir / name).string() + " " +
                   (dir / "v.npy").string());
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.output, Catch::Contains(std::string(name) + ":") && Catch::Contains("1e300") &&
                             Catch::Contains("float32"));
    CHECK_FALSE(fs::exists(dir / "v.npy"));
  }

  // data import: the bad files are skipped (with --strict, fatal) and nothing non-finite lands.
  const fs::path src = dir / "bvh";
  fs::create_directories(src);
  fs::copy_file(dir / "man.bvh", src / "good.bvh");
  fs::copy_file(dir / "pos_huge.bvh", src / "pos_huge.bvh");
  const fs::path mapping = writeMapping(dir / "ours.json", "");
  const std::string import = xmogenExe() + " data import --format bvh " + src.string() +
                             " --mapping " + mapping.string() + " --out ";
  r = runCommand(import + (dir / "strict").string() + " --strict");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("pos_huge.bvh:") && Catch::Contains("float32"));
  CHECK_FALSE(fs::exists(dir / "strict"));
  r = runCommand(import + (dir / "ds").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("skipped " + (src / "pos_huge.bvh").string()));
  const xmogen::Dataset ds = xmogen::Dataset::open(dir / "ds");
  REQUIRE(ds.clips().size() == 1);
  for (float v : xmogen::readNpy(dir / "ds" / "stats" / "mean.npy").data) CHECK(std::isfinite(v));

  // humanml3d: the float64 clip is the only one, so nothing can be imported.
  fs::create_directories(dir / "hml" / "new_joints");
  fs::copy_file(dir / "f8_big.npy", dir / "hml" / "new_joints" / "000001.npy");
  r = runCommand(xmogenExe() + " data import --format humanml3d " + (dir / "hml").string() +
                 " --out " + (dir / "hml_ds").string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("no clip could be imported") &&
                           Catch::Contains("000001.npy") && Catch::Contains("float32"));
  CHECK_FALSE(fs::exists(dir / "hml_ds"));
  fs::remove_all(dir);
}

TEST_CASE("data import and merge refuse an --out that is, holds or lies inside a source",
          "[import][merge]") {
  // `data import --format bvh SRC --out SRC --force` replaced SRC, the user's .bvh files, by
  // the dataset and exited 0.
  const fs::path dir = xmogen::test::freshTempPath("self_out");
  const fs::path src = dir / "mocap";
  fs::create_directories(src);
  writeManBvh(src / "a.bvh", 0);
  writeManBvh(src / "b.bvh", 1);
  const fs::path mapping = writeMapping(dir / "ours.json", "");
  const std::string import = xmogenExe() + " data import --format bvh " + src.string() +
                             " --mapping " + mapping.string() + " --force --out ";
  for (const fs::path& out : {src, src / "", src / "ds", dir}) {
    INFO(out.string());
    const auto r = runCommand(import + out.string());
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.output, Catch::Contains("--out " + out.string()) &&
                             Catch::Contains("source " + src.string()));
    CHECK(fs::exists(src / "a.bvh"));
    CHECK(fs::exists(src / "b.bvh"));
    CHECK(fileCount(src) == 2);
  }
  // A single file as SRC: its folder is refused too.
  auto r = runCommand(xmogenExe() + " data import --format bvh " + (src / "a.bvh").string() +
                      " --mapping " + mapping.string() + " --force --out " + src.string());
  CHECK(r.exit_code == 1);
  CHECK(fileCount(src) == 2);

  // humanml3d and merge share the refusal.
  const fs::path hml = dir / "hml";
  writeHumanMl3dSource(hml, 2);
  r = runCommand(xmogenExe() + " data import --format humanml3d " + hml.string() + " --out " +
                 hml.string() + " --force");
  CHECK(r.exit_code == 1);
  CHECK(fileCount(hml) == 4);
  r = runCommand(xmogenExe() + " data import --format humanml3d " + hml.string() + " --out " +
                 (dir / "ds").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const size_t ds_files = fileCount(dir / "ds");
  r = runCommand(xmogenExe() + " data merge " + (dir / "ds").string() + " --out " +
                 (dir / "ds").string() + " --unseen 0 --force");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("input dataset"));
  CHECK(fileCount(dir / "ds") == ds_files);
  CHECK(xmogen::Dataset::open(dir / "ds").clips().size() == 2);
  fs::remove_all(dir);
}

TEST_CASE("data import refuses captions that are not UTF-8 and a captions folder", "[import]") {
  const fs::path dir = xmogen::test::freshTempPath("captions_utf8");
  const fs::path src = dir / "mocap";
  fs::create_directories(src);
  writeManBvh(src / "walk.bvh", 0);
  const fs::path mapping = writeMapping(dir / "ours.json", "");
  xmogen::writeFileAtomically(dir / "latin1.csv", "walk.bvh,a man walks to the caf\xe9\n");
  fs::create_directories(dir / "captions_dir");
  const std::string import = xmogenExe() + " data import --format bvh " + src.string() +
                             " --mapping " + mapping.string() + " --out " + (dir / "ds").string() +
                             " --captions ";
  auto r = runCommand(import + (dir / "latin1.csv").string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("latin1.csv:1") && Catch::Contains("not valid UTF-8"));
  CHECK_FALSE(fs::exists(dir / "ds"));
  r = runCommand(import + (dir / "captions_dir").string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("captions_dir") && Catch::Contains("not a file"));
  CHECK_FALSE(fs::exists(dir / "ds"));

  // humanml3d texts/: the clip is skipped naming the line, fatal under --strict.
  const fs::path hml = dir / "hml";
  writeHumanMl3dSource(hml, 1);
  xmogen::writeFileAtomically(hml / "texts" / "000000.txt",
                              "a man moves#a/DET#0#0\nna\xefve#x#0#0\n");
  r = runCommand(xmogenExe() + " data import --format humanml3d " + hml.string() + " --out " +
                 (dir / "hml_ds").string() + " --strict");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("000000.txt:2") && Catch::Contains("not valid UTF-8"));
  CHECK_FALSE(fs::exists(dir / "hml_ds"));
  fs::remove_all(dir);
}

TEST_CASE("data import --fps outside 1 to 1000 is a usage error", "[import]") {
  // 1e-3 made 1.18M frames of a 40-frame clip; 1e-300 crashed in std::vector.
  const fs::path out = xmogen::test::freshTempPath("fps_out");
  for (const char* fps : {"1e-3", "1e-300", "0.5", "1001", "-30", "0"}) {
    INFO(fps);
    const auto r = runCommand(xmogenExe() + " data import --format animo4d /nonexistent --fps " +
                              fps + " --out " + out.string());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("--fps must be a source frame rate from 1 to 1000, got '" +
                                         std::string(fps) + "'"));
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("convert --mapping maps a rig the built-in tables miss, as its advice says", "[import]") {
  const fs::path dir = xmogen::test::freshTempPath("convert_mapping");
  fs::create_directories(dir);
  writeManBvh(dir / "ours.bvh", 0);
  // Every joint renamed: neither a built-in table nor our own names match.
  const std::string renamed = std::regex_replace(xmogen::readFile(dir / "ours.bvh"),
                                                 std::regex("(ROOT|JOINT) (\\S+)"), "$1 rig_$2");
  xmogen::writeFileAtomically(dir / "odd.bvh", renamed);
  const std::string convert =
      xmogenExe() + " convert " + (dir / "odd.bvh").string() + " " + (dir / "odd.npy").string();
  auto r = runCommand(convert);
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("--mapping FILE.json"));
  CHECK_FALSE(fs::exists(dir / "odd.npy"));
  const fs::path mapping = writeMapping(dir / "rig.json", "rig_");
  r = runCommand(convert + " --mapping " + mapping.string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  // Exported at 30 fps and resampled back to 20: the same length within a frame.
  CHECK(std::abs(xmogen::readClipNpy(dir / "odd.npy").frames - manClip(0).frames) <= 1);
  // A mapping that does not exist names the file; one with .npy input is a usage error.
  r = runCommand(convert + " --mapping " + (dir / "absent.json").string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("absent.json"));
  r = runCommand(xmogenExe() + " convert " + (dir / "odd.npy").string() + " " +
                 (dir / "x.npy").string() + " --mapping " + mapping.string());
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("--mapping applies to .bvh input only"));
  CHECK_FALSE(fs::exists(dir / "x.npy"));
  fs::remove_all(dir);
}
