// The motion representation of DESIGN §2: 76 features per frame, "essential feature groups".
//
// Row t of the features of a clip with T frames (t = 0..T-2) describes frame t+1 relative to
// frame t:
//   [0]     root yaw increment as a half angle: asin(y) of the yaw quaternion taking the facing
//           heading of frame t to that of frame t+1 (= delta/2, positive = turning left);
//   [1:3]   root x/z displacement from frame t to t+1, in the facing frame of frame t;
//   [3]     root (pelvis) height of frame t+1;
//   [4:76]  joints 1..24 of frame t+1: x/z relative to the root and rotated into frame t+1's
//           facing frame, y absolute.
// Decoding integrates the yaw and displacement from a start root (x, z, heading), so decoding
// the features of a clip from its frame-0 root gives back frames 1..T-1 exactly (up to float32
// storage). Facing comes from skeleton.h's facingHeading (hips and shoulders, one sign).
#pragma once

#include <vector>

#include "core/motion_clip.h"

namespace xmogen {

constexpr int kFeatureDim = 76;
constexpr int kRootYawFeature = 0;
constexpr int kRootVelocityFeature = 1;  // two values: x, z
constexpr int kRootHeightFeature = 3;
constexpr int kJointFeatures = 4;  // 24 joints * 3

struct MotionFeatures {
  int rows = 0;
  std::vector<float> values;  // rows * kFeatureDim, row-major

  MotionFeatures() = default;
  explicit MotionFeatures(int num_rows)
      : rows(num_rows), values(static_cast<size_t>(num_rows) * kFeatureDim, 0.0f) {}
  float at(int row, int col) const { return values[static_cast<size_t>(row) * kFeatureDim + col]; }
  float& at(int row, int col) { return values[static_cast<size_t>(row) * kFeatureDim + col]; }
};

// Where decoding starts: the root's ground position and facing heading of the frame before the
// first row (frame 0 of the encoded clip).
struct RootStart {
  double x = 0, z = 0;
  double heading_rad = 0;
};

// Requires clip.frames >= 2 (throws std::invalid_argument otherwise).
MotionFeatures encodeFeatures(const MotionClip& clip);
// One frame per row.
MotionClip decodeFeatures(const MotionFeatures& features, const RootStart& start = {});
// The root start of frame `t` of a clip (decode from rootStartOf(clip) to reproduce the clip).
RootStart rootStartOf(const MotionClip& clip, int t = 0);

}  // namespace xmogen
