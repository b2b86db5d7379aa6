// Bringing mapped 25-joint frames from any source (BVH, KIT-ML, AniMo4D) into our conventions
// (DESIGN §2): metres, y-up, facing +Z at frame 0 with the root over the origin, floor at y = 0
// (the lowest foot of the clip), 20 fps, every bone at one length. One implementation, so every
// importer lands on the same conventions in the same way.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/motion_clip.h"

namespace xmogen {

// Frames x 25 joints in the source's units and axes.
using JointFrames = std::vector<std::vector<Vec3>>;

// The source's up direction: axis 0..2 (x, y, z) and sign +-1.
struct UpAxis {
  int axis = 1;
  int sign = 1;
  std::string name() const;  // "+Y", "-Z", ...
};

// Up axis from the mean over the clip of the vector from the feet to the upper body (frame 0
// alone is not enough: the MANN dog lies down at the start of some clips). Sources are y-up
// unless another axis clearly wins (more than twice the y component).
UpAxis detectUpAxis(const JointFrames& frames, BodyPlan plan);
// Rotation taking `up` to +Y.
Vec3 toYUp(const Vec3& v, const UpAxis& up);

// Mean hip-to-ankle length of the two legs of one frame (hind legs for quadrupeds).
double legLength(const Vec3* joints25);

// Parses `unit` names: m, cm, mm, in, cmu (CMU's 0.056444 m). Returns false for anything else.
bool parseLengthUnit(const std::string& unit, double* metres_per_unit);

// Metres per source unit chosen among m, cm, mm, in and CMU's unit (see parseLengthUnit) as
// the one that brings `leg_units` closest to `expected_leg_m` on a log scale.
double detectMetresPerUnit(double leg_units, double expected_leg_m);

// Our skeleton is rigid: each bone keeps the source's direction and gets its median length over
// the clip (sources bend inside our bones, and resampling shortens bones a little), and the
// children of the two branching joints (pelvis, spine3) keep one shape turned by the per-frame
// least-squares rotation (core/rotation_fit.h). `max_shift_m` receives the largest distance a
// joint moved.
MotionClip rigidifyFrames(const JointFrames& frames, double* max_shift_m);

struct ClipNormalizeOptions {
  BodyPlan plan = BodyPlan::kBiped;
  double source_fps = kFps;
  std::optional<double> metres_per_unit;  // empty = detectMetresPerUnit against expected_leg_m
  double expected_leg_m = 0;              // 0 = by body plan (biped 0.85 m, quadruped 0.4 m)
  std::optional<UpAxis> up;               // empty = detectUpAxis
};

struct ClipNormalizeReport {
  double metres_per_unit = 1;
  UpAxis up;
  double max_rigidify_shift_m = 0;
};

// Units, up axis, 20 fps, rigid bones, facing +Z at frame 0, root over the origin, floor at the
// lowest foot joint (footJoints(plan)) of the clip. Throws std::runtime_error naming `source`
// when the clip is empty, its legs have zero length or a result is not finite as float32.
MotionClip normalizeClip(JointFrames frames, const ClipNormalizeOptions& options,
                         const std::string& source, ClipNormalizeReport* report = nullptr);

}  // namespace xmogen
