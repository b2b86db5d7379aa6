// KIT-ML import: a synthetic walk in millimetres at 12.5 fps, turned to face +X and lifted off
// the floor, must come out in metres at 20 fps, facing +Z, feet on the floor, bones preserved.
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

// Rotation about the x axis through `pivot` (a leg or arm swinging forward/back).
Vec3 swing(const Vec3& p, const Vec3& pivot, double a) {
  const Vec3 v = p - pivot;
  return pivot +
         Vec3{v.x, v.y * std::cos(a) - v.z * std::sin(a), v.y * std::sin(a) + v.z * std::cos(a)};
}

// KIT joints (mm) of a walking figure facing +Z, left on +X, at time t seconds.
std::array<Vec3, kKitJoints> kitWalkFrame(double t) {
  std::array<Vec3, kKitJoints> k;
  k[0] = {0, 1000, 0};
  k[1] = {0, 1100, 0};
  k[2] = {0, 1250, 0};
  k[3] = {0, 1450, 0};
  k[4] = {0, 1600, 0};
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? 1 : -1;  // left on +X
    const double a = 0.3 * std::sin(2 * kPi * 0.5 * t) * (side == 0 ? 1 : -1);
    const int arm = side == 0 ? 5 : 8, leg = side == 0 ? 11 : 16;
    const Vec3 shoulder{180 * x, 1420, 0};
    k[arm] = shoulder;
    k[arm + 1] = swing({180 * x, 1150, 0}, shoulder, -a);
    k[arm + 2] = swing({180 * x, 900, 0}, shoulder, -a);
    const Vec3 hip{100 * x, 950, 0};
    k[leg] = hip;
    k[leg + 1] = swing({100 * x, 520, 0}, hip, a);
    k[leg + 2] = swing({100 * x, 90, 0}, hip, a);
    k[leg + 3] = swing({100 * x, 40, 40}, hip, a);
    k[leg + 4] = swing({100 * x, 20, 160}, hip, a);
  }
  // Walk forward at 1.2 m/s, then turn the whole clip to face +X and lift it by 50 mm.
  for (Vec3& v : k) {
    v.z += 1200 * t;
    v = rotateY(v, kPi / 2) + Vec3{500, 50, -300};
  }
  return k;
}

}  // namespace

TEST_CASE("import: KIT-ML joints map onto our skeleton", "[import]") {
  const auto k = kitWalkFrame(0);
  const auto p = kitToSkeleton(k.data());
  CHECK((p[kNeck] - k[3]).norm() == 0);
  CHECK((p[kSpine3] - k[2]).norm() == 0);
  CHECK((p[kLeftCollar] - (k[3] + k[5]) * 0.5).norm() < 1e-9);
  CHECK((p[kLeftFoot] - k[15]).norm() == 0);
  CHECK((p[kRightWrist] - k[10]).norm() == 0);
  CHECK((p[kTail3] - k[0]).norm() == 0);
}

TEST_CASE("import: KIT-ML clip in mm at 12.5 fps -> metres, 20 fps, +Z, floor, bones", "[import]") {
  const fs::path src = fs::temp_directory_path() / "xmogen_import_test_kit";
  const fs::path out = fs::temp_directory_path() / "xmogen_import_test_kit_out";
  fs::remove_all(src);
  fs::remove_all(out);
  fs::create_directories(src / "new_joints");
  fs::create_directories(src / "texts");
  const int frames = 51;  // 4 s at 12.5 fps
  std::vector<float> data;
  for (int t = 0; t < frames; ++t)
    for (const Vec3& v : kitWalkFrame(t / 12.5)) {
      data.push_back(static_cast<float>(v.x));
      data.push_back(static_cast<float>(v.y));
      data.push_back(static_cast<float>(v.z));
    }
  writeNpyFloat32(src / "new_joints" / "00001.npy", {frames, kKitJoints, 3}, data.data());
  writeFileAtomically(src / "texts" / "00001.txt", "a person walks#a/DET person/NOUN#0#0\n");

  DatasetImportOptions opt;
  opt.out = out;
  const auto s = importKitDataset(src, opt);
  REQUIRE(s.imported == 1);
  const Dataset d = Dataset::open(out);
  CHECK(d.clips()[0].source == "kit");
  CHECK(d.readCaptions("00001")[0].text == "a person walks");
  const MotionClip clip = d.readClip("00001");
  CHECK(clip.frames == (frames - 1) * 20 / 12.5 + 1);  // 4 s at 20 fps

  // Facing +Z at frame 0, left on +X, root over the origin.
  const auto f0 = clip.frame(0);
  CHECK(std::abs(facingHeading(f0.data())) < 1e-3);
  CHECK(f0[kLeftHip].x > f0[kRightHip].x);
  CHECK(std::hypot(f0[kPelvis].x, f0[kPelvis].z) < 1e-5);
  // Walking at 1.2 m/s along +Z for 4 s.
  const Vec3 last = clip.joint(clip.frames - 1, kPelvis);
  CHECK(last.z == Approx(4.8).margin(0.01));
  CHECK(std::abs(last.x) < 0.01);
  // Floor at the lowest foot (the swinging toe dips below its standing height).
  double lowest = 1e9;
  for (int t = 0; t < clip.frames; ++t)
    for (int j : footJoints(BodyPlan::kBiped)) lowest = std::min(lowest, clip.joint(t, j).y);
  CHECK(std::abs(lowest) < 1e-5);
  double lowest_src_mm = 1e9;
  for (int t = 0; t < frames; ++t)
    for (int j : {13, 15, 18, 20})
      lowest_src_mm = std::min(lowest_src_mm, kitWalkFrame(t / 12.5)[j].y);
  CHECK(f0[kPelvis].y == Approx((1050 - lowest_src_mm) / 1000).margin(2e-3));
  // Bones preserved (mm -> m) and constant over time.
  for (int t = 0; t < clip.frames; t += 7) {
    const BoneLengths b = boneLengthsOf(clip.frame(t).data());
    CHECK(b[kLeftKnee - 1] == Approx(std::hypot(0.0, 0.43)).margin(1e-3));   // thigh
    CHECK(b[kRightAnkle - 1] == Approx(0.43).margin(1e-3));                  // shin
    CHECK(b[kLeftElbow - 1] == Approx(0.27).margin(1e-3));                   // upper arm
    CHECK(b[kHead - 1] == Approx(0.15).margin(1e-3));                        // BLN -> BUN
    CHECK(b[kLeftFoot - 1] == Approx(std::hypot(0.07, 0.16)).margin(1e-3));  // ankle -> toe
  }
}
