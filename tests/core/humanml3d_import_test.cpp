// HumanML3D and KIT-ML importers: clips, captions and splits carried over; errors name the file
// and line; KIT clips land in our units, fps and facing with their bone lengths.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/clip_io.h"
#include "core/dataset.h"
#include "core/dataset_import.h"
#include "core/npy.h"
#include "test_paths.h"

namespace fs = std::filesystem;
using namespace xmogen;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("xmogen_import_test_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void writeText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  writeFileAtomically(path, text);
}

// A synthetic (T, 22, 3) HumanML3D-like clip: a T-pose-ish standing figure drifting forward.
NpyArray syntheticHumanMl3d(int frames) {
  NpyArray a;
  a.shape = {frames, 22, 3};
  a.data.resize(static_cast<size_t>(frames) * 22 * 3);
  for (int t = 0; t < frames; ++t)
    for (int j = 0; j < 22; ++j) {
      double* v = &a.data[(static_cast<size_t>(t) * 22 + j) * 3];
      v[0] = 0.1 * (j % 5) - 0.2;
      v[1] = 0.05 * j + 0.01 * t;
      v[2] = 0.02 * t + 0.001 * j;
    }
  return a;
}

void writeNpy(const fs::path& path, const NpyArray& a) {
  std::vector<float> f(a.data.begin(), a.data.end());
  fs::create_directories(path.parent_path());
  writeNpyFloat32(path, a.shape, f.data());
}

}  // namespace

TEST_CASE("import: HumanML3D text lines drop tokens and keep times", "[import]") {
  const Caption c = parseHumanMl3dTextLine(
      "a man kicks with his left leg.#a/DET man/NOUN kick/VERB#0.0#0.0", "t.txt:1");
  CHECK(c.text == "a man kicks with his left leg.");
  CHECK(c.start_s == 0);
  CHECK(c.end_s == 0);
  const Caption seg = parseHumanMl3dTextLine("he waves#he/PRON wave/VERB#1.5#3.25\r", "t.txt:2");
  CHECK(seg.text == "he waves");
  CHECK(seg.start_s == 1.5);
  CHECK(seg.end_s == 3.25);
  CHECK_THROWS_WITH(parseHumanMl3dTextLine("no tokens#0#0", "t.txt:3"),
                    Catch::Contains("t.txt:3") && Catch::Contains("caption#tokens#start#end"));
  CHECK_THROWS_WITH(parseHumanMl3dTextLine("a#b/X#soon#0", "t.txt:4"),
                    Catch::Contains("t.txt:4") && Catch::Contains("'start'"));
  CHECK_THROWS_WITH(parseHumanMl3dTextLine("a#b/X#3#1", "t.txt:5"),
                    Catch::Contains("t.txt:5") && Catch::Contains("before start"));
}

TEST_CASE("import: HumanML3D folder round-trips clips, captions and splits", "[import]") {
  const fs::path src = scratch("hml_src"), out = scratch("hml_out") / "ds";
  // The real clip and the README's captions of item 000000 where ../shared has them.
  const fs::path real_clip = test::sharedPath("realdata/human/humanml3d/new_joints/012314.npy");
  const fs::path real_caps =
      test::sharedPath("realdata/human/humanml3d/captions_000000_from_README.txt");
  std::vector<std::string> ids = {"000001", "000002", "000003"};
  writeNpy(src / "new_joints" / "000001.npy", syntheticHumanMl3d(40));
  writeNpy(src / "new_joints" / "000002.npy", syntheticHumanMl3d(25));
  writeNpy(src / "new_joints" / "000003.npy", syntheticHumanMl3d(30));
  writeText(src / "texts" / "000001.txt",
            "a person walks forward.#a/DET person/NOUN walk/VERB forward/ADV#0.0#0.0\n"
            "then turns#then/ADV turn/VERB#0.5#1.5\n");
  writeText(src / "texts" / "000002.txt", "jumps#jump/VERB#0.0#0.0\n");
  writeText(src / "texts" / "000003.txt", "sits#sit/VERB#0.0#0.0\n");
  std::string train = "000001\n", val = "000002\n", test_ids = "000003\n";
  size_t real_lines = 0;
  if (!real_clip.empty() && !real_caps.empty()) {
    fs::create_directories(src / "new_joints");
    fs::copy_file(real_clip, src / "new_joints" / "012314.npy");
    const std::string caps = readFile(real_caps);
    for (char c : caps) real_lines += c == '\n';
    writeText(src / "texts" / "012314.txt", caps);
    train += "012314\n";
    ids.push_back("012314");
  }
  writeText(src / "train.txt", train);
  writeText(src / "val.txt", val);
  writeText(src / "test.txt", test_ids);

  DatasetImportOptions opt;
  opt.out = out;
  const DatasetImportSummary s = importHumanMl3dDataset(src, opt);
  CHECK(s.imported == static_cast<int>(ids.size()));
  CHECK(s.skipped.empty());
  const Dataset d = Dataset::open(out);
  REQUIRE(d.clips().size() == ids.size());
  REQUIRE(d.species().find("human_adult_man"));
  CHECK(d.clips()[0].species == "human_adult_man");
  CHECK(d.clips()[0].source == "humanml3d");
  CHECK(d.split("train").size() == ids.size() - 2);
  CHECK(d.split("val") == std::vector<std::string>{"000002"});
  CHECK(d.split("test") == std::vector<std::string>{"000003"});
  CHECK(d.readStats().std[5] > 0);

  // Positions equal within 1e-6 after the 22 -> 25 mapping (tail on the pelvis).
  for (const std::string& id : ids) {
    INFO(id);
    const NpyArray orig = readNpy(src / "new_joints" / (id + ".npy"));
    const MotionClip clip = d.readClip(id);
    REQUIRE(clip.frames == orig.shape[0]);
    double worst = 0;
    for (int t = 0; t < clip.frames; ++t) {
      for (int j = 0; j < 22; ++j) {
        const Vec3 p = clip.joint(t, j);
        const double* o = &orig.data[(static_cast<size_t>(t) * 22 + j) * 3];
        worst = std::max({worst, std::abs(p.x - o[0]), std::abs(p.y - o[1]), std::abs(p.z - o[2])});
      }
      for (int j = kTail1; j <= kTail3; ++j)
        CHECK((clip.joint(t, j) - clip.joint(t, 0)).norm() == 0);
    }
    CHECK(worst <= 1e-6);
  }
  const auto caps = d.readCaptions("000001");
  REQUIRE(caps.size() == 2);
  CHECK(caps[0].text == "a person walks forward.");
  CHECK(caps[1].text == "then turns");
  CHECK(caps[1].start_s == 0.5);
  CHECK(caps[1].end_s == 1.5);
  if (real_lines > 0) {
    const auto real = d.readCaptions("012314");
    REQUIRE(real.size() == real_lines);
    CHECK(real[0].text == "a man kicks something or someone with his left leg.");
    for (const Caption& c : real) CHECK(c.text.find('/') == std::string::npos);  // no tokens
  }
}

TEST_CASE("import: a malformed HumanML3D text line names the file and line", "[import]") {
  const fs::path src = scratch("hml_bad"), out = scratch("hml_bad_out") / "ds";
  writeNpy(src / "new_joints" / "000001.npy", syntheticHumanMl3d(20));
  writeNpy(src / "new_joints" / "000002.npy", syntheticHumanMl3d(20));
  writeText(src / "texts" / "000001.txt", "fine#fine/ADJ#0#0\n");
  writeText(src / "texts" / "000002.txt", "fine#fine/ADJ#0#0\nbroken line without fields\n");
  DatasetImportOptions opt;
  opt.out = out;
  // Skipped and reported by default...
  const DatasetImportSummary s = importHumanMl3dDataset(src, opt);
  CHECK(s.imported == 1);
  REQUIRE(s.skipped.size() == 1);
  CHECK_THAT(s.skipped[0],
             Catch::Contains("000002.txt:2") && Catch::Contains("caption#tokens#start#end"));
  // ... and fatal with strict, leaving the old dataset in place.
  opt.strict = opt.force = true;
  CHECK_THROWS_WITH(importHumanMl3dDataset(src, opt), Catch::Contains("000002.txt:2"));
  CHECK(Dataset::open(out).clips().size() == 1);
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    CHECK(e.path().filename().string().find(".partial-") == std::string::npos);
}

TEST_CASE("import: a folder with nothing importable is an error and writes nothing", "[import]") {
  const fs::path src = scratch("hml_none"), out = scratch("hml_none_out") / "ds";
  fs::create_directories(src / "new_joints");
  writeText(src / "new_joints" / "000001.npy", "not an npy file");
  DatasetImportOptions opt;
  opt.out = out;
  CHECK_THROWS_WITH(importHumanMl3dDataset(src, opt),
                    Catch::Contains("no clip could be imported") && Catch::Contains("000001.npy"));
  CHECK_FALSE(fs::exists(out));
  CHECK_THROWS_WITH(importHumanMl3dDataset(scratch("hml_empty"), opt),
                    Catch::Contains("new_joints"));
}

TEST_CASE("import: HumanML3D captions that are not UTF-8 are refused naming file and line",
          "[import]") {
  const fs::path src = scratch("hml_latin1"), out = scratch("hml_latin1_out") / "ds";
  writeNpy(src / "new_joints" / "000001.npy", syntheticHumanMl3d(20));
  writeNpy(src / "new_joints" / "000002.npy", syntheticHumanMl3d(20));
  writeText(src / "texts" / "000001.txt", "a man walks#a/DET#0#0\n");
  // Latin-1 "caf\xe9", as a non-UTF-8 export writes it.
  writeText(src / "texts" / "000002.txt", "a man walks#a/DET#0#0\na man in a caf\xe9#x#0#0\n");
  DatasetImportOptions opt;
  opt.out = out;
  const DatasetImportSummary s = importHumanMl3dDataset(src, opt);
  CHECK(s.imported == 1);
  REQUIRE(s.skipped.size() == 1);
  CHECK_THAT(s.skipped[0], Catch::Contains("000002.txt:2") && Catch::Contains("UTF-8") &&
                               Catch::Contains("byte 15"));
  CHECK_THROWS_WITH(parseAnimoTextLine("cat#f#caf\xe9#x#0#0", "a.txt:3"),
                    Catch::Contains("a.txt:3: not valid UTF-8"));
}

TEST_CASE("import: a HumanML3D texts entry that is a folder skips its clip, naming it",
          "[import]") {
  const fs::path src = scratch("hml_textdir"), out = scratch("hml_textdir_out") / "ds";
  writeNpy(src / "new_joints" / "000001.npy", syntheticHumanMl3d(20));
  writeNpy(src / "new_joints" / "000002.npy", syntheticHumanMl3d(20));
  writeText(src / "texts" / "000001.txt", "a man walks#a/DET#0#0\n");
  // Read as a file, a folder gives no lines: the clip would have come in without captions.
  fs::create_directories(src / "texts" / "000002.txt");
  DatasetImportOptions opt;
  opt.out = out;
  const DatasetImportSummary s = importHumanMl3dDataset(src, opt);
  CHECK(s.imported == 1);
  REQUIRE(s.skipped.size() == 1);
  CHECK_THAT(s.skipped[0], Catch::Contains("000002.txt") && Catch::Contains("is a folder"));
}

TEST_CASE("import: a float64 clip value beyond float32 range is skipped, never written as inf",
          "[import]") {
  const fs::path src = scratch("hml_f8"), out = scratch("hml_f8_out") / "ds";
  writeNpy(src / "new_joints" / "000001.npy", syntheticHumanMl3d(20));
  NpyArray big = syntheticHumanMl3d(20);
  big.data[5] = 1e300;
  fs::create_directories(src / "new_joints");
  writeNpyFloat64(src / "new_joints" / "000002.npy", big.shape, big.data.data());
  DatasetImportOptions opt;
  opt.out = out;
  const DatasetImportSummary s = importHumanMl3dDataset(src, opt);
  CHECK(s.imported == 1);
  REQUIRE(s.skipped.size() == 1);
  CHECK_THAT(s.skipped[0], Catch::Contains("000002.npy") && Catch::Contains("(0, 1, 2)") &&
                               Catch::Contains("float32"));
  CHECK_FALSE(fs::exists(out / "joints" / "000002.npy"));
  for (float v : readNpy(out / "stats" / "mean.npy").data) CHECK(std::isfinite(v));
}

TEST_CASE("import: an --out that is, holds or lies inside SRC is refused and deletes nothing",
          "[import]") {
  // `data import SRC --out SRC --force` replaced the source folder by the dataset.
  const fs::path root = scratch("hml_self"), src = root / "src";
  writeNpy(src / "new_joints" / "000001.npy", syntheticHumanMl3d(20));
  writeText(src / "texts" / "000001.txt", "a man walks#a/DET#0#0\n");
  DatasetImportOptions opt;
  opt.force = true;
  for (const fs::path& out :
       {src, fs::path(src.string() + "/"), src / ".", src / "ds", root, src / ".." / "src"}) {
    INFO(out.string());
    opt.out = out;
    CHECK_THROWS_WITH(importHumanMl3dDataset(src, opt),
                      Catch::Contains("--out " + out.string()) && Catch::Contains(src.string()));
    CHECK(fs::exists(src / "new_joints" / "000001.npy"));
    CHECK(fs::exists(src / "texts" / "000001.txt"));
    CHECK_FALSE(fs::exists(src / "ds"));
  }
  for (const auto& e : fs::directory_iterator(root))
    CHECK(e.path().filename().string().find(".partial-") == std::string::npos);
  // A sibling whose name starts with the source's is apart from it.
  opt.out = root / "src_ds";
  CHECK(importHumanMl3dDataset(src, opt).imported == 1);
}
