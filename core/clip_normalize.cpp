#include "core/clip_normalize.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/median.h"
#include "core/resample.h"
#include "core/rotation_fit.h"

namespace xmogen {

namespace {

struct UnitCandidate {
  const char* name;
  double metres;
};
// CMU's own unit: the ASF/AMC "length" is 1/0.45 inch = 0.056444 m (mocap.cs.cmu.edu FAQ).
constexpr UnitCandidate kUnits[] = {
    {"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}, {"in", 0.0254}, {"cmu", 0.056444}};

// Children of the two branching joints whose bones form one rigid piece in our skeleton.
constexpr int kPelvisChildren[] = {kLeftHip, kRightHip, kSpine1, kTail1};
constexpr int kChestChildren[] = {kNeck, kLeftCollar, kRightCollar};

// Our skeleton is rigid: fixed bone lengths, and at a branching joint (pelvis, spine3) fixed
// angles between the children. A rig can bend inside one of our bones (the dog's carpus lies
// between our elbow and fore paw; CMU's Neck1 between our neck and head) or move its children
// relative to each other (CMU's LHipJoint/RHipJoint rotate under Hips). Each bone keeps the rig's
// direction and gets its median length; a branching joint's children keep one shape (their mean
// in the joint's best-fit frame) turned by the per-frame least-squares rotation. Joints are placed
// from the parent down, so the result is exactly representable by rotations of one skeleton.
class Rigidifier {
 public:
  explicit Rigidifier(const std::vector<std::vector<Vec3>>& raw) : raw_(raw) {
    for (int j = 1; j < kNumJoints; ++j) {
      std::vector<double> l(raw.size());
      for (size_t t = 0; t < raw.size(); ++t) l[t] = (raw[t][j] - raw[t][parentOf(j)]).norm();
      lengths_[j - 1] = upperMedian(l);
    }
    fitShape(kPelvisChildren, &pelvis_);
    fitShape(kChestChildren, &chest_);
  }

  MotionClip run(double* max_shift_m) const {
    MotionClip clip(static_cast<int>(raw_.size()));
    *max_shift_m = 0;
    for (size_t t = 0; t < raw_.size(); ++t) {
      std::array<Vec3, kNumJoints> p;
      p[kPelvis] = raw_[t][kPelvis];
      std::array<bool, kNumJoints> placed{};
      if (pelvis_.valid) placeShape(t, kPelvis, pelvis_, p, placed);
      for (int j = 1; j < kNumJoints; ++j) {
        if (!placed[j]) p[j] = p[parentOf(j)] + direction(t, j) * lengths_[j - 1];
        if (j == kSpine3 && chest_.valid) placeShape(t, kSpine3, chest_, p, placed);
        *max_shift_m = std::max(*max_shift_m, (p[j] - raw_[t][j]).norm());
      }
      clip.setFrame(static_cast<int>(t), p);
    }
    return clip;
  }

 private:
  struct Shape {
    bool valid = false;
    std::vector<int> children;
    std::vector<Vec3> offsets;  // rigid child offsets in the shape's own frame
    std::vector<Quat> frames;   // per clip frame: shape frame -> world
  };

  Vec3 direction(size_t t, int j) const { return (raw_[t][j] - raw_[t][parentOf(j)]).normalized(); }
  Vec3 offset(size_t t, int j) const { return direction(t, j) * lengths_[j - 1]; }

  template <size_t N>
  void fitShape(const int (&candidates)[N], Shape* shape) {
    for (int c : candidates)
      if (lengths_[c - 1] > 1e-6) shape->children.push_back(c);
    const size_t n = shape->children.size();
    if (n < 2) return;
    const std::vector<double> w(n, 1.0);
    // Start from frame 0's shape, then refit it as the mean of the frames seen from the fitted
    // rotations (two refinements are plenty: the shapes barely change).
    shape->offsets.resize(n);
    for (size_t k = 0; k < n; ++k) shape->offsets[k] = offset(0, shape->children[k]);
    shape->frames.assign(raw_.size(), Quat{});
    for (int pass = 0; pass < 3; ++pass) {
      std::vector<Vec3> sum(n);
      std::vector<Vec3> now(n);
      for (size_t t = 0; t < raw_.size(); ++t) {
        for (size_t k = 0; k < n; ++k) now[k] = offset(t, shape->children[k]);
        if (!fitRotation(shape->offsets, now, w, &shape->frames[t])) return;
        for (size_t k = 0; k < n; ++k) sum[k] += shape->frames[t].conjugate().rotate(now[k]);
      }
      if (pass == 2) break;
      for (size_t k = 0; k < n; ++k)
        shape->offsets[k] = sum[k].normalized() * lengths_[shape->children[k] - 1];
    }
    shape->valid = true;
  }

  static void placeShape(size_t t, int joint, const Shape& s, std::array<Vec3, kNumJoints>& p,
                         std::array<bool, kNumJoints>& placed) {
    for (size_t k = 0; k < s.children.size(); ++k) {
      p[s.children[k]] = p[joint] + s.frames[t].rotate(s.offsets[k]);
      placed[s.children[k]] = true;
    }
  }

  const std::vector<std::vector<Vec3>>& raw_;
  BoneLengths lengths_{};
  Shape pelvis_, chest_;
};

}  // namespace

std::string UpAxis::name() const { return std::string(sign > 0 ? "+" : "-") + "XYZ"[axis]; }

UpAxis detectUpAxis(const JointFrames& frames, BodyPlan plan) {
  Vec3 rise{};
  for (const auto& p : frames) {
    const Vec3 feet = (p[kLeftAnkle] + p[kRightAnkle]) * 0.5;
    const Vec3 top = plan == BodyPlan::kBiped ? p[kNeck] : (p[kPelvis] + p[kSpine3]) * 0.5;
    rise += top - feet;
  }
  const double comps[3] = {rise.x, rise.y, rise.z};
  UpAxis up;
  for (int a = 0; a < 3; ++a)
    if (std::abs(comps[a]) > 2 * std::abs(comps[1]) &&
        std::abs(comps[a]) > std::abs(comps[up.axis]))
      up.axis = a;
  up.sign = comps[up.axis] >= 0 ? 1 : -1;
  return up;
}

Vec3 toYUp(const Vec3& v, const UpAxis& up) {
  if (up.axis == 1) return up.sign > 0 ? v : Vec3{v.x, -v.y, -v.z};
  if (up.axis == 2) return up.sign > 0 ? Vec3{v.x, v.z, -v.y} : Vec3{v.x, -v.z, v.y};
  return up.sign > 0 ? Vec3{-v.y, v.x, v.z} : Vec3{v.y, -v.x, v.z};
}

double legLength(const Vec3* p) {
  const double left = (p[kLeftKnee] - p[kLeftHip]).norm() + (p[kLeftAnkle] - p[kLeftKnee]).norm();
  const double right =
      (p[kRightKnee] - p[kRightHip]).norm() + (p[kRightAnkle] - p[kRightKnee]).norm();
  return 0.5 * (left + right);
}

bool parseLengthUnit(const std::string& unit, double* metres) {
  for (const UnitCandidate& u : kUnits) {
    if (unit == u.name) {
      *metres = u.metres;
      return true;
    }
  }
  return false;
}

double detectMetresPerUnit(double leg_units, double expected_leg_m) {
  double best = std::numeric_limits<double>::infinity(), scale = 1;
  for (const UnitCandidate& u : kUnits) {
    const double miss = std::abs(std::log(leg_units * u.metres / expected_leg_m));
    if (miss < best) {
      best = miss;
      scale = u.metres;
    }
  }
  return scale;
}

MotionClip rigidifyFrames(const JointFrames& raw, double* max_shift_m) {
  return Rigidifier(raw).run(max_shift_m);
}

MotionClip normalizeClip(JointFrames frames, const ClipNormalizeOptions& opt,
                         const std::string& source, ClipNormalizeReport* report) {
  if (frames.empty()) throw std::runtime_error(source + ": the clip has no frames");
  for (const auto& f : frames)
    if (f.size() != static_cast<size_t>(kNumJoints))
      throw std::runtime_error(source + ": internal error: a frame does not have 25 joints");
  if (!(opt.source_fps > 0))
    throw std::runtime_error(source + ": source fps must be positive, got " +
                             std::to_string(opt.source_fps));
  const UpAxis up = opt.up ? *opt.up : detectUpAxis(frames, opt.plan);

  const double leg_units = legLength(frames[0].data());
  if (!(leg_units > 0)) throw std::runtime_error(source + ": the mapped legs have zero length");
  double scale = 1;
  if (opt.metres_per_unit) {
    scale = *opt.metres_per_unit;
  } else {
    const double expected =
        opt.expected_leg_m > 0 ? opt.expected_leg_m : (opt.plan == BodyPlan::kBiped ? 0.85 : 0.4);
    scale = detectMetresPerUnit(leg_units, expected);
  }

  for (auto& f : frames)
    for (Vec3& v : f) v = toYUp(v, up) * scale;
  const JointFrames resampled = resampleFrames(frames, opt.source_fps, kFps);
  double max_shift = 0;
  MotionClip clip = rigidifyFrames(resampled, &max_shift);

  // Face +Z at frame 0 with the root over the origin, floor at the lowest foot of the clip.
  const auto f0 = clip.frame(0);
  const double heading = facingHeading(f0.data());
  const Vec3 origin{f0[kPelvis].x, 0, f0[kPelvis].z};
  double floor_y = std::numeric_limits<double>::infinity();
  for (int t = 0; t < clip.frames; ++t)
    for (int j : footJoints(opt.plan)) floor_y = std::min(floor_y, clip.joint(t, j).y);
  for (int t = 0; t < clip.frames; ++t) {
    for (int j = 0; j < kNumJoints; ++j) {
      Vec3 v = rotateY(clip.joint(t, j) - origin, -heading);
      v.y -= floor_y;
      clip.setJoint(t, j, v);
      // Every source value fits float32 (the readers check), but FK sums and unit scaling of
      // huge ones can still leave it: such a clip must not reach a dataset or an export.
      const Vec3 stored = clip.joint(t, j);
      if (!std::isfinite(stored.x) || !std::isfinite(stored.y) || !std::isfinite(stored.z))
        throw std::runtime_error(source + ": frame " + std::to_string(t) + " joint " +
                                 std::string(jointName(j)) +
                                 " is not finite in metres as float32; the source's coordinates "
                                 "are too large");
    }
  }
  if (report) {
    report->metres_per_unit = scale;
    report->up = up;
    report->max_rigidify_shift_m = max_shift;
  }
  return clip;
}

}  // namespace xmogen
