// Every BVH in ../shared/realdata through the importer: each imports into our conventions or is
// refused with a reason (DESIGN §2-3). Skips with a message where ../shared is absent.
#include "core/bvh_import.h"

#include <algorithm>
#include <filesystem>

#include <catch2/catch.hpp>

#include "core/motion_quality.h"
#include "test_paths.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

std::vector<fs::path> realBvhFiles() {
  std::vector<fs::path> files;
  const fs::path root = test::sharedPath("realdata");
  if (root.empty()) return files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.path().extension() == ".bvh") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

// Height of the top of the body above the lowest foot in the same frame; the 95th percentile
// over the clip (standing frames, not the crouch or the sit).
double standingHeight(const MotionClip& c, BodyPlan plan) {
  std::vector<double> h;
  for (int t = 0; t < c.frames; ++t) {
    double foot = 1e9;
    for (int j : footJoints(plan)) foot = std::min(foot, c.joint(t, j).y);
    // Humans: the crown is about a neck-to-head length above the head joint; quadrupeds: withers.
    const double top = plan == BodyPlan::kBiped
                           ? c.joint(t, kHead).y + (c.joint(t, kHead) - c.joint(t, kNeck)).norm()
                           : c.joint(t, kSpine3).y;
    h.push_back(top - foot);
  }
  std::sort(h.begin(), h.end());
  return h[h.size() * 95 / 100];
}

}  // namespace

TEST_CASE("real BVH files import into our conventions", "[bvh][realdata]") {
  const auto files = realBvhFiles();
  if (files.empty()) return;
  int imported = 0, feet_down = 0;
  for (const fs::path& f : files) {
    INFO(f.string());
    BvhImportReport r;
    MotionClip c;
    try {
      c = importBvh(f, {}, &r);
    } catch (const std::runtime_error& e) {
      // A refusal must say which file and what is missing.
      CHECK_THAT(e.what(), Catch::Contains(f.string()));
      continue;
    }
    ++imported;
    const MotionQuality q = measureMotionQuality(c, footJoints(r.plan));
    CHECK(q.max_bone_std_m < 0.005);
    // The rig bends inside one of our bones by at most a few centimetres.
    CHECK(r.max_rigidify_shift_m < 0.05);
    // The floor is at the lowest foot, and each foot reaches within 3 cm of it at its lowest
    // (human feet: ankle or toe; quadrupeds: hind feet; the elephant's rig ends at the wrist and
    // the MANN dog's fore-paw End Sites sit ~7 cm above its hind paws, so fore feet are not
    // judged). Some captures legitimately keep a foot up (CMU subject 3 walks on uneven terrain),
    // so this must hold for 90% of the files rather than all.
    bool all_feet_down = true;
    const std::vector<std::vector<int>> feet =
        r.plan == BodyPlan::kBiped
            ? std::vector<std::vector<int>>{{kLeftAnkle, kLeftFoot}, {kRightAnkle, kRightFoot}}
            : std::vector<std::vector<int>>{{kLeftFoot}, {kRightFoot}};
    for (const auto& foot : feet) {
      double lowest = 1e9;
      for (int t = 0; t < c.frames; ++t)
        for (int j : foot) lowest = std::min(lowest, c.joint(t, j).y);
      CHECK(lowest > -0.001);
      if (lowest >= 0.03) {
        all_feet_down = false;
        WARN(f.string() << ": " << jointName(foot.back()) << " never comes closer than " << lowest
                        << " m to the floor");
      }
    }
    feet_down += all_feet_down;
    const auto f0 = c.frame(0);
    CHECK(std::abs(radToDeg(facingHeading(f0.data()))) < 10);
    const double height = standingHeight(c, r.plan);
    INFO("standing height " << height << " m, table " << r.table);
    if (r.plan == BodyPlan::kBiped) {
      CHECK(height > 1.4);
      CHECK(height < 2.0);
    } else if (r.table == "mann_dog") {
      // Height at the shoulder from the fore leg's bones (the dog sits or lies in some clips).
      const auto f = c.frame(0);
      const double withers = (f[kLeftShoulder] - f[kLeftCollar]).norm() +
                             (f[kLeftElbow] - f[kLeftShoulder]).norm() +
                             (f[kLeftWrist] - f[kLeftElbow]).norm();
      INFO("fore leg " << withers << " m");
      CHECK(withers > 0.3);
      CHECK(withers < 0.8);
    }
  }
  CHECK(imported == static_cast<int>(files.size()));
  CHECK(feet_down >= 0.9 * imported);
}

TEST_CASE("the two encodings of CMU 01_01 agree after import", "[bvh][realdata]") {
  const auto a_path = test::sharedPath("realdata/human/cmu_bvh_cgspeed/01_01.bvh");
  const auto b_path = test::sharedPath("realdata/human/cmu_bvh_iclone_ccrig/001_01.bvh");
  if (a_path.empty() || b_path.empty()) return;
  const MotionClip a = importBvh(a_path), b = importBvh(b_path);
  CHECK(std::abs(a.frames - b.frames) <= 1);
  const int n = std::min(a.frames, b.frames);
  // The Character Creator retarget is a taller body (its root travels ~1.17x as far) whose
  // hips and shoulders give a facing a few degrees off; align frame 0 by scaling with the leg
  // length ratio and by the one yaw that best maps one path onto the other.
  auto leg = [](const MotionClip& c) {
    const auto f = c.frame(0);
    return (f[kLeftKnee] - f[kLeftHip]).norm() + (f[kLeftAnkle] - f[kLeftKnee]).norm();
  };
  const double scale = leg(a) / leg(b);
  // The root of each rig sits at a different place in the pelvis; the midpoint of the hip joints
  // is the same anatomical point in both.
  auto root = [](const MotionClip& c, int t) {
    return (c.joint(t, kLeftHip) + c.joint(t, kRightHip)) * 0.5;
  };
  double cross_sum = 0, dot_sum = 0;
  for (int t = 0; t < n; ++t) {
    const Vec3 pa = root(a, t) - root(a, 0), pb = (root(b, t) - root(b, 0)) * scale;
    cross_sum += pb.z * pa.x - pb.x * pa.z;
    dot_sum += pb.x * pa.x + pb.z * pa.z;
  }
  const double yaw = std::atan2(cross_sum, dot_sum);
  double worst = 0;
  for (int t = 0; t < n; ++t) {
    const Vec3 pa = root(a, t) - root(a, 0), pb = rotateY((root(b, t) - root(b, 0)) * scale, yaw);
    worst = std::max(worst, std::hypot(pa.x - pb.x, pa.z - pb.z));
  }
  INFO("scale " << scale << ", yaw " << radToDeg(yaw) << " deg, largest root distance " << worst
                << " m");
  CHECK(std::abs(radToDeg(yaw)) < 15);
  CHECK(worst < 0.05);
}
