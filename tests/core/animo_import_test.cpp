// AniMo4D import: 30-joint quadruped clips (cm, 30 fps) with species text lines; species
// resolved against the table or measured from the clips; the hind foot placed below the hock.
#include <cmath>
#include <filesystem>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/dataset.h"
#include "core/dataset_import.h"
#include "core/npy.h"

namespace fs = std::filesystem;
using namespace xmogen;

namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 swing(const Vec3& p, const Vec3& pivot, double a) {
  const Vec3 v = p - pivot;
  return pivot +
         Vec3{v.x, v.y * std::cos(a) - v.z * std::sin(a), v.y * std::sin(a) + v.z * std::cos(a)};
}

// A walking quadruped in AniMo's 30-joint layout, centimetres, facing +Z, left on +X.
// `mirror` writes it as a left-handed export would (x negated, labels unchanged).
std::vector<Vec3> animoFrame(double t, bool mirror) {
  std::vector<Vec3> a(kAnimoJoints);
  a[0] = {0, 60, -40};   // root (rump)
  a[1] = {0, 65, 30};    // chest (withers)
  a[2] = {0, 75, 45};    // neck1
  a[3] = {0, 85, 60};    // head
  a[4] = {0, 80, 66};    // jaw
  a[5] = {3, 88, 62};    // eye.L
  a[6] = {-3, 88, 62};   // eye.R
  a[9] = {0, 62, -48};   // tail1
  a[10] = {0, 55, -47};  // anus
  a[11] = {0, 55, -65};  // tail2
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? 1 : -1;
    const double ph = 2 * kPi * 1.0 * t + (side == 0 ? 0 : kPi);
    a[7 + side] = {8 * x, 62, 32};  // clavicle
    const int f = side == 0 ? 12 : 16, r = side == 0 ? 20 : 25;
    const Vec3 shoulder{9 * x, 48, 38};
    a[f] = shoulder;
    a[f + 1] = swing({9 * x, 28, 34}, shoulder, 0.25 * std::sin(ph));
    a[f + 2] = swing({9 * x, 2, 36}, shoulder, 0.25 * std::sin(ph));
    a[f + 3] = swing({9 * x, 15, 35}, shoulder, 0.25 * std::sin(ph));
    const Vec3 hip{10 * x, 58, -40};
    a[r] = hip;
    a[r + 1] = swing({10 * x, 35, -30}, hip, 0.25 * std::sin(ph + kPi));
    a[r + 2] = swing({10 * x, 15, -40}, hip, 0.25 * std::sin(ph + kPi));
    a[r + 3] = swing({10 * x, 25, -35}, hip, 0.25 * std::sin(ph + kPi));
    a[r + 4] = swing({10 * x, 46, -35}, hip, 0.25 * std::sin(ph + kPi));
  }
  for (Vec3& v : a) {
    v.z += 80 * t;  // 0.8 m/s
    if (mirror) v.x = -v.x;
  }
  return a;
}

void writeAnimoClip(const fs::path& path, int frames, bool mirror) {
  std::vector<float> data;
  for (int t = 0; t < frames; ++t)
    for (const Vec3& v : animoFrame(t / 30.0, mirror)) {
      data.push_back(static_cast<float>(v.x));
      data.push_back(static_cast<float>(v.y));
      data.push_back(static_cast<float>(v.z));
    }
  fs::create_directories(path.parent_path());
  writeNpyFloat32(path, {frames, kAnimoJoints, 3}, data.data());
}

void writeText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  writeFileAtomically(path, text);
}

}  // namespace

TEST_CASE("import: AniMo4D text lines", "[import]") {
  const AnimoTextLine l =
      parseAnimoTextLine("Tiger#female#a tiger walks#a/DET tiger/NOUN walk/VERB#0.0#2.5", "x:1");
  CHECK(l.species == "Tiger");
  CHECK(l.gender == "female");
  CHECK(l.caption.text == "a tiger walks");
  CHECK(l.caption.end_s == 2.5);
  CHECK_THROWS_WITH(parseAnimoTextLine("Tiger#a tiger walks#0#0", "x.txt:7"),
                    Catch::Contains("x.txt:7") && Catch::Contains("species#gender#caption"));
}

TEST_CASE("import: species names resolve by id, display name or lemma", "[import]") {
  const SpeciesTable& t = builtinSpecies();
  REQUIRE(resolveSpecies(t, "Tiger"));
  CHECK(resolveSpecies(t, "Tiger")->id == "tiger");
  CHECK(resolveSpecies(t, "dog labrador")->id == "dog_labrador");
  CHECK(resolveSpecies(t, "Dog-Labrador!")->id == "dog_labrador");
  CHECK(resolveSpecies(t, "glyptodont") == nullptr);
  const Species s = measuredSpecies("Glypto-Dont", t.at("tiger").bones);
  CHECK(s.id == "glypto_dont");
  CHECK(s.family == "unknown");
  CHECK(s.plan == BodyPlan::kQuadruped);
  CHECK(SpeciesTable({s}).size() == 1);  // passes the table's validity rules
}

TEST_CASE("import: AniMo4D folder -> quadruped clips, resolved and measured species", "[import]") {
  const fs::path src = fs::temp_directory_path() / "xmogen_import_test_animo";
  const fs::path out = fs::temp_directory_path() / "xmogen_import_test_animo_out";
  fs::remove_all(src);
  fs::remove_all(out);
  writeAnimoClip(src / "new_joints" / "a001.npy", 61, false);
  writeAnimoClip(src / "new_joints" / "a002.npy", 61, true);
  writeAnimoClip(src / "new_joints" / "a003.npy", 61, false);
  writeAnimoClip(src / "new_joints" / "a004.npy", 10, false);
  writeText(src / "texts" / "a001.txt",
            "Tiger#male#a tiger walks forward#a/DET tiger/NOUN#0.0#0.0\n"
            "Tiger#male#it strides#it/PRON stride/VERB#0.5#1.5\n");
  writeText(src / "texts" / "a002.txt", "Glyptodont#female#an armoured beast walks#x/X#0#0\n");
  writeText(src / "texts" / "a003.txt",
            "glyptodont#male#it walks#x/X#0#0\nGlyptodont#male#it ambles#x/X#0#0\n");
  writeText(src / "texts" / "a004.txt", "Tiger#m#a#a/X#0#0\nLion#m#b#b/X#0#0\n");
  writeText(src / "train.txt", "a001\na002\n");
  writeText(src / "test.txt", "a003\n");

  DatasetImportOptions opt;
  opt.out = out;
  const DatasetImportSummary s = importAnimoDataset(src, opt);
  CHECK(s.imported == 3);
  REQUIRE(s.skipped.size() == 1);  // a004: two species in one clip
  CHECK_THAT(s.skipped[0], Catch::Contains("a004.txt:2") && Catch::Contains("Lion"));

  const Dataset d = Dataset::open(out);
  REQUIRE(d.species().size() == 2);
  REQUIRE(d.species().find("tiger"));
  const Species* g = d.species().find("glyptodont");
  REQUIRE(g);
  CHECK(g->family == "unknown");
  CHECK(g->plan == BodyPlan::kQuadruped);
  CHECK(g->has_tail);
  CHECK(d.split("train") == std::vector<std::string>{"a001", "a002"});
  CHECK(d.split("test") == std::vector<std::string>{"a003"});
  CHECK(d.readCaptions("a001").size() == 2);
  CHECK(d.readCaptions("a001")[1].start_s == 0.5);

  for (const char* id : {"a001", "a002", "a003"}) {
    INFO(id);
    const MotionClip clip = d.readClip(id);
    CHECK(clip.frames == 41);  // 2 s at 30 fps -> 20 fps
    const auto f0 = clip.frame(0);
    // Facing +Z (even for the mirrored export), left on +X, head in front of the rump.
    CHECK(std::abs(facingHeading(f0.data())) < 1e-3);
    CHECK(f0[kLeftHip].x > f0[kRightHip].x);
    CHECK(f0[kHead].z > f0[kPelvis].z);
    // cm -> m: hip -> knee is |(0, -23, 10)| cm; the hind foot reaches the fore feet's floor
    // from the hock (15 cm above it minus the 2 cm fore foot height = 13 cm).
    const BoneLengths b = boneLengthsOf(f0.data());
    CHECK(b[kLeftKnee - 1] == Approx(std::hypot(0.23, 0.10)).margin(1e-3));
    CHECK(b[kLeftFoot - 1] == Approx(0.13).margin(2e-3));
    CHECK(b[kTail3 - 1] == Approx(b[kTail2 - 1]).margin(1e-4));
    double lowest = 1e9;
    for (int t = 0; t < clip.frames; ++t)
      for (int j : footJoints(BodyPlan::kQuadruped)) lowest = std::min(lowest, clip.joint(t, j).y);
    CHECK(std::abs(lowest) < 1e-5);
    // 0.8 m/s along +Z for 2 s.
    CHECK(clip.joint(clip.frames - 1, kPelvis).z == Approx(1.6).margin(0.01));
  }
  // The measured species has the clips' bone lengths.
  const BoneLengths clip_bones = boneLengthsOf(d.readClip("a002").frame(0).data());
  for (int i = 0; i < kNumBones; ++i) CHECK(g->bones[i] == Approx(clip_bones[i]).margin(1e-5));
}

TEST_CASE("import: AniMo4D units and fps options", "[import]") {
  const fs::path src = fs::temp_directory_path() / "xmogen_import_test_animo_units";
  fs::remove_all(src);
  writeAnimoClip(src / "a.npy", 31, false);
  const MotionClip cm = importAnimoClip(src / "a.npy", std::nullopt, 30);
  const MotionClip as_m = importAnimoClip(src / "a.npy", 1.0, 30);
  const MotionClip slow = importAnimoClip(src / "a.npy", 0.01, 15);
  CHECK(cm.frames == 21);
  CHECK(slow.frames == 41);
  const double leg_cm = boneLengthsOf(cm.frame(0).data())[kLeftAnkle - 1];
  const double leg_m = boneLengthsOf(as_m.frame(0).data())[kLeftAnkle - 1];
  CHECK(leg_m == Approx(100 * leg_cm).epsilon(1e-4));
  CHECK_THROWS_WITH(importAnimoClip(src / "missing.npy", std::nullopt, 30),
                    Catch::Contains("missing.npy"));
}

TEST_CASE("import: an AniMo4D source fps outside 1 to 1000 is refused before anything is written",
          "[import]") {
  // 1e-3 fps made a 1.18M-frame clip, 1e-300 a vector beyond max_size().
  const fs::path src = fs::temp_directory_path() / "xmogen_import_test_animo_fps";
  const fs::path out = fs::temp_directory_path() / "xmogen_import_test_animo_fps_out";
  fs::remove_all(src);
  fs::remove_all(out);
  writeAnimoClip(src / "new_joints" / "a001.npy", 31, false);
  writeText(src / "texts" / "a001.txt", "Tiger#male#a tiger walks#a/DET#0#0\n");
  DatasetImportOptions opt;
  opt.out = out;
  for (double fps : {1e-3, 1e-300, 0.5, 1000.5, -30.0}) {
    INFO(fps);
    opt.source_fps = fps;
    CHECK_THROWS_WITH(importAnimoDataset(src, opt),
                      Catch::Contains("source fps") && Catch::Contains("1 to 1000"));
    CHECK_FALSE(fs::exists(out));
  }
  opt.source_fps = 1;  // the slowest rate taken: 31 frames become 30 s at 20 fps
  CHECK(importAnimoDataset(src, opt).frames == 601);
}

TEST_CASE("import: AniMo4D hind foot length comes from the standing frames", "[import]") {
  // Standing, then lying: the body drops 30 cm and the hocks rest on the ground.
  std::vector<std::vector<Vec3>> frames;
  for (int t = 0; t < 10; ++t) frames.push_back(animoFrame(0, false));
  for (int t = 0; t < 10; ++t) {
    std::vector<Vec3> lying = animoFrame(0, false);
    for (int j = 0; j < kAnimoJoints; ++j)
      if (j != 14 && j != 18) lying[j].y -= 30;  // fore feet stay on the ground
    lying[22].y = lying[27].y = 2;               // hocks down
    frames.push_back(lying);
  }
  const auto mapped = animoClipToSkeleton(frames);
  REQUIRE(mapped.size() == frames.size());
  for (const auto& p : mapped) {
    CHECK((p[kLeftAnkle] - p[kLeftFoot]).norm() == Approx(13.0).margin(1e-4));  // cm
    CHECK(p[kLeftFoot].x == p[kLeftAnkle].x);
  }
  // Standing frame: the hind foot reaches the fore feet's floor.
  CHECK(mapped[0][kLeftFoot].y == Approx(mapped[0][kLeftWrist].y).margin(0.05));
}
