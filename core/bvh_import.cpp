#include "core/bvh_import.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/resample.h"

namespace xmogen {

namespace {

struct UnitCandidate {
  const char* name;
  double metres;
};
// CMU's own unit: the ASF/AMC "length" is 1/0.45 inch = 0.056444 m (mocap.cs.cmu.edu FAQ).
constexpr UnitCandidate kUnits[] = {
    {"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}, {"in", 0.0254}, {"cmu", 0.056444}};

double legLength(const std::array<Vec3, kNumJoints>& p) {
  const double left = (p[kLeftKnee] - p[kLeftHip]).norm() + (p[kLeftAnkle] - p[kLeftKnee]).norm();
  const double right =
      (p[kRightKnee] - p[kRightHip]).norm() + (p[kRightAnkle] - p[kRightKnee]).norm();
  return 0.5 * (left + right);
}

// Rotation taking the file's up axis to +Y, as a function on vectors; `axis` 0..2, sign +-1.
Vec3 toYUp(const Vec3& v, int axis, int sign) {
  if (axis == 1) return sign > 0 ? v : Vec3{v.x, -v.y, -v.z};
  if (axis == 2) return sign > 0 ? Vec3{v.x, v.z, -v.y} : Vec3{v.x, -v.z, v.y};
  return sign > 0 ? Vec3{-v.y, v.x, v.z} : Vec3{v.y, -v.x, v.z};
}

// Counts separate ground contacts among the rig's leaf joints in a pose (leaves within 5% of
// the rig's extent above its lowest point, merged when closer than 15% of the extent).
int countGroundContacts(const BvhFile& bvh, const std::vector<Vec3>& g, int up_axis, int up_sign) {
  std::vector<bool> has_child(bvh.joints.size(), false);
  for (const BvhJoint& j : bvh.joints)
    if (j.parent >= 0) has_child[j.parent] = true;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  std::vector<Vec3> up(g.size());
  for (size_t i = 0; i < g.size(); ++i) {
    up[i] = toYUp(g[i], up_axis, up_sign);
    lo = std::min(lo, up[i].y);
    hi = std::max(hi, up[i].y);
  }
  const double extent = std::max(hi - lo, 1e-9);
  std::vector<Vec3> contacts;
  for (size_t i = 0; i < g.size(); ++i) {
    if (has_child[i] || up[i].y - lo > 0.05 * extent) continue;
    const bool near_existing = std::any_of(contacts.begin(), contacts.end(), [&](const Vec3& c) {
      return std::hypot(c.x - up[i].x, c.z - up[i].z) < 0.15 * extent;
    });
    if (!near_existing) contacts.push_back(up[i]);
  }
  return static_cast<int>(contacts.size());
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// Our skeleton has fixed bone lengths; a rig can bend inside one of our bones (the dog's carpus
// lies between our elbow and fore foot; CMU's Neck1 between our neck and head). Each bone keeps
// the rig's direction and gets its median length over the clip, placed from its parent down.
MotionClip rigidify(const std::vector<std::vector<Vec3>>& raw, double* max_shift_m) {
  const int frames = static_cast<int>(raw.size());
  BoneLengths lengths{};
  for (int j = 1; j < kNumJoints; ++j) {
    std::vector<double> l(frames);
    for (int t = 0; t < frames; ++t) l[t] = (raw[t][j] - raw[t][parentOf(j)]).norm();
    lengths[j - 1] = median(l);
  }
  MotionClip clip(frames);
  *max_shift_m = 0;
  for (int t = 0; t < frames; ++t) {
    std::array<Vec3, kNumJoints> p;
    p[kPelvis] = raw[t][kPelvis];
    for (int j = 1; j < kNumJoints; ++j) {
      const Vec3 dir = (raw[t][j] - raw[t][parentOf(j)]).normalized();
      p[j] = p[parentOf(j)] + dir * lengths[j - 1];
      *max_shift_m = std::max(*max_shift_m, (p[j] - raw[t][j]).norm());
    }
    clip.setFrame(t, p);
  }
  return clip;
}

}  // namespace

bool parseLengthUnit(const std::string& unit, double* metres) {
  for (const UnitCandidate& u : kUnits) {
    if (unit == u.name) {
      *metres = u.metres;
      return true;
    }
  }
  return false;
}

MotionClip importBvh(const std::filesystem::path& path, const BvhImportOptions& options,
                     BvhImportReport* report) {
  return importBvh(readBvh(path), path.string(), options, report);
}

MotionClip importBvh(const BvhFile& bvh, const std::string& source, const BvhImportOptions& opt,
                     BvhImportReport* report) {
  const ResolvedMapping mapping = resolveRigMapping(bvh, source, opt.mapping);
  const BodyPlan plan = mapping.table->plan;

  std::vector<std::vector<Vec3>> frames(bvh.frames);
  for (int f = 0; f < bvh.frames; ++f) {
    const auto p = mapFrame(bvh, mapping, bvhGlobalPositions(bvh, f));
    frames[f].assign(p.begin(), p.end());
  }
  // Up axis: the mean over the clip of the vector from the feet to the upper body. Frame 0 alone
  // is not enough (the MANN dog lies down at the start of some clips), and the rest pose of a BVH
  // (its OFFSETs) may lie in any orientation. Files are y-up unless another axis clearly wins.
  Vec3 rise{};
  for (const auto& p : frames) {
    const Vec3 feet = (p[kLeftAnkle] + p[kRightAnkle]) * 0.5;
    const Vec3 top = plan == BodyPlan::kBiped ? p[kNeck] : (p[kPelvis] + p[kSpine3]) * 0.5;
    rise += top - feet;
  }
  const double comps[3] = {rise.x, rise.y, rise.z};
  int up_axis = 1;
  for (int a = 0; a < 3; ++a)
    if (std::abs(comps[a]) > 2 * std::abs(comps[1]) &&
        std::abs(comps[a]) > std::abs(comps[up_axis]))
      up_axis = a;
  const int up_sign = comps[up_axis] >= 0 ? 1 : -1;

  // Legs are counted in the frame where the pelvis stands highest (the subject is most likely
  // standing there, not lying with its head and tail on the ground).
  int standing = 0;
  for (int f = 1; f < bvh.frames; ++f)
    if (toYUp(frames[f][kPelvis], up_axis, up_sign).y >
        toYUp(frames[standing][kPelvis], up_axis, up_sign).y)
      standing = f;
  const int contacts =
      countGroundContacts(bvh, bvhGlobalPositions(bvh, standing), up_axis, up_sign);
  if (contacts > 4)
    throw std::runtime_error(source + ": the rig touches the ground in " +
                             std::to_string(contacts) + " separate places while standing (frame " +
                             std::to_string(standing) +
                             "); bodies with more than four legs are not "
                             "supported");

  // Units.
  double scale = 1;
  std::array<Vec3, kNumJoints> first;
  std::copy(frames[0].begin(), frames[0].end(), first.begin());
  const double leg_units = legLength(first);  // bone lengths: the same in every frame
  if (!(leg_units > 0)) throw std::runtime_error(source + ": the mapped legs have zero length");
  if (opt.metres_per_unit) {
    scale = *opt.metres_per_unit;
  } else {
    const double expected =
        opt.expected_leg_m > 0 ? opt.expected_leg_m : (plan == BodyPlan::kBiped ? 0.85 : 0.4);
    double best = std::numeric_limits<double>::infinity();
    for (const UnitCandidate& u : kUnits) {
      const double miss = std::abs(std::log(leg_units * u.metres / expected));
      if (miss < best) {
        best = miss;
        scale = u.metres;
      }
    }
  }

  for (auto& f : frames)
    for (Vec3& v : f) v = toYUp(v, up_axis, up_sign) * scale;
  const auto resampled = resampleFrames(frames, bvh.fps(), kFps);
  double max_shift = 0;
  MotionClip clip = rigidify(resampled, &max_shift);

  // Face +Z at frame 0 with the root over the origin, floor at the lowest foot of the clip.
  const auto f0 = clip.frame(0);
  const double heading = facingHeading(f0.data());
  const Vec3 origin{f0[kPelvis].x, 0, f0[kPelvis].z};
  double floor_y = std::numeric_limits<double>::infinity();
  for (int t = 0; t < clip.frames; ++t)
    for (int j : footJoints(plan)) floor_y = std::min(floor_y, clip.joint(t, j).y);
  for (int t = 0; t < clip.frames; ++t) {
    for (int j = 0; j < kNumJoints; ++j) {
      Vec3 v = rotateY(clip.joint(t, j) - origin, -heading);
      v.y -= floor_y;
      clip.setJoint(t, j, v);
    }
  }
  if (report) {
    report->table = mapping.table->name;
    report->plan = plan;
    report->metres_per_unit = scale;
    report->up_axis = std::string(up_sign > 0 ? "+" : "-") + "XYZ"[up_axis];
    report->source_fps = bvh.fps();
    report->source_frames = bvh.frames;
    report->max_rigidify_shift_m = max_shift;
  }
  return clip;
}

}  // namespace xmogen
