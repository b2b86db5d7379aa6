// Normalisation statistics of motion features (DESIGN §2): per-dimension mean, and a standard
// deviation averaged inside each of the four feature groups (root yaw, root x/z velocity, root
// height, joints), so that no single joint coordinate is blown up by a tiny variance.
#pragma once

#include <array>
#include <filesystem>
#include <vector>

#include "core/motion_features.h"

namespace xmogen {

// Running sums of features, kept in double. Merging in a fixed order gives bit-identical
// statistics however the work was split across threads.
struct FeatureMoments {
  std::array<double, kFeatureDim> sum{};
  std::array<double, kFeatureDim> sum_sq{};
  double rows = 0;

  void add(const MotionFeatures& f);
  void merge(const FeatureMoments& other);
};

struct FeatureStats {
  std::array<float, kFeatureDim> mean{};
  std::array<float, kFeatureDim> std{};

  // Accumulated in double over every row of every clip. A group whose spread is (near) zero
  // gets std 1 so normalising never divides by zero.
  static FeatureStats compute(const std::vector<const MotionFeatures*>& clips);
  static FeatureStats fromMoments(const FeatureMoments& m);
  // stats/mean.npy and stats/std.npy, float32 (76,). Throws naming the file on errors.
  static FeatureStats load(const std::filesystem::path& stats_dir);
  void save(const std::filesystem::path& stats_dir) const;

  void normalize(MotionFeatures& f) const;
  void denormalize(MotionFeatures& f) const;
};

// The four groups as [begin, end) column ranges.
constexpr std::array<std::array<int, 2>, 4> kFeatureGroups{
    {{0, 1}, {1, 3}, {3, 4}, {4, kFeatureDim}}};

}  // namespace xmogen
