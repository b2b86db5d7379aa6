#include "core/feature_stats.h"

#include <cmath>
#include <stdexcept>

#include "core/npy.h"

namespace xmogen {

void FeatureMoments::add(const MotionFeatures& f) {
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < kFeatureDim; ++c) {
      const double v = f.at(r, c);
      sum[c] += v;
      sum_sq[c] += v * v;
    }
  }
  rows += f.rows;
}

void FeatureMoments::merge(const FeatureMoments& o) {
  for (int c = 0; c < kFeatureDim; ++c) {
    sum[c] += o.sum[c];
    sum_sq[c] += o.sum_sq[c];
  }
  rows += o.rows;
}

FeatureStats FeatureStats::compute(const std::vector<const MotionFeatures*>& clips) {
  FeatureMoments m;
  for (const MotionFeatures* f : clips) m.add(*f);
  return fromMoments(m);
}

FeatureStats FeatureStats::fromMoments(const FeatureMoments& m) {
  const double n = m.rows;
  const auto& sum = m.sum;
  const auto& sum_sq = m.sum_sq;
  if (n < 2) throw std::invalid_argument("FeatureStats: need at least 2 feature rows");
  FeatureStats s;
  std::array<double, kFeatureDim> sd{};
  for (int c = 0; c < kFeatureDim; ++c) {
    const double mean = sum[c] / n;
    s.mean[c] = static_cast<float>(mean);
    sd[c] = std::sqrt(std::max(0.0, sum_sq[c] / n - mean * mean) * n / (n - 1));
  }
  for (const auto& [begin, end] : kFeatureGroups) {
    double g = 0;
    for (int c = begin; c < end; ++c) g += sd[c];
    g /= (end - begin);
    if (!(g > 1e-8)) g = 1.0;
    for (int c = begin; c < end; ++c) s.std[c] = static_cast<float>(g);
  }
  return s;
}

FeatureStats FeatureStats::load(const std::filesystem::path& dir) {
  FeatureStats s;
  const NpyArray m = readNpy(dir / "mean.npy");
  const NpyArray d = readNpy(dir / "std.npy");
  if (m.shape != std::vector<int64_t>{kFeatureDim})
    throw std::runtime_error((dir / "mean.npy").string() + ": shape must be (76,)");
  if (d.shape != std::vector<int64_t>{kFeatureDim})
    throw std::runtime_error((dir / "std.npy").string() + ": shape must be (76,)");
  for (int c = 0; c < kFeatureDim; ++c) {
    if (!std::isfinite(m.data[c]))
      throw std::runtime_error((dir / "mean.npy").string() + ": value " + std::to_string(c) +
                               " is not finite");
    if (!(d.data[c] > 0) || !std::isfinite(d.data[c]))
      throw std::runtime_error((dir / "std.npy").string() + ": value " + std::to_string(c) +
                               " must be a positive finite number");
    s.mean[c] = static_cast<float>(m.data[c]);
    s.std[c] = static_cast<float>(d.data[c]);
  }
  return s;
}

void FeatureStats::save(const std::filesystem::path& dir) const {
  std::filesystem::create_directories(dir);
  writeNpyFloat32(dir / "mean.npy", {kFeatureDim}, mean.data());
  writeNpyFloat32(dir / "std.npy", {kFeatureDim}, std.data());
}

void FeatureStats::normalize(MotionFeatures& f) const {
  for (int r = 0; r < f.rows; ++r)
    for (int c = 0; c < kFeatureDim; ++c) f.at(r, c) = (f.at(r, c) - mean[c]) / std[c];
}

void FeatureStats::denormalize(MotionFeatures& f) const {
  for (int r = 0; r < f.rows; ++r)
    for (int c = 0; c < kFeatureDim; ++c) f.at(r, c) = f.at(r, c) * std[c] + mean[c];
}

}  // namespace xmogen
