#include "models/feature_decoder.h"

#include <stdexcept>
#include <string>

#include "core/motion_features.h"
#include "core/skeleton.h"

namespace xmogen {

namespace {

torch::Tensor statTensor(const std::array<float, kFeatureDim>& v) {
  torch::Tensor t = torch::empty({kFeatureDim}, torch::kFloat32);
  for (int i = 0; i < kFeatureDim; ++i) t[i] = v[i];
  return t;
}

void checkFeatures(const torch::Tensor& x, const char* what) {
  if (x.dim() != 3 || x.size(2) != kFeatureDim)
    throw std::runtime_error(std::string(what) + ": expected features of shape (B, T, 76), got " +
                             c10::str(x.sizes()));
}

// Index tensors of the joint table, built once.
const torch::Tensor& parentIndex() {
  static const torch::Tensor index = [] {
    std::vector<int64_t> p;
    for (int j = 1; j < kNumJoints; ++j) p.push_back(parentOf(j));
    return torch::tensor(p, torch::kInt64);
  }();
  return index;
}

}  // namespace

FeatureDecoder::FeatureDecoder(const FeatureStats& stats)
    : mean_(statTensor(stats.mean)), std_(statTensor(stats.std)) {}

FeatureDecoder::FeatureDecoder(torch::Tensor mean, torch::Tensor std)
    : mean_(std::move(mean)), std_(std::move(std)) {
  if (mean_.numel() != kFeatureDim || std_.numel() != kFeatureDim)
    throw std::runtime_error("FeatureDecoder: expected (76,) mean and std, got " +
                             c10::str(mean_.sizes()) + " and " + c10::str(std_.sizes()));
}

torch::Tensor FeatureDecoder::denormalize(const torch::Tensor& x) const {
  return x * std_.to(x.device()) + mean_.to(x.device());
}

torch::Tensor FeatureDecoder::normalize(const torch::Tensor& raw) const {
  return (raw - mean_.to(raw.device())) / std_.to(raw.device());
}

torch::Tensor FeatureDecoder::localPositions(const torch::Tensor& x) const {
  checkFeatures(x, "FeatureDecoder::localPositions");
  const torch::Tensor f = denormalize(x);
  const int64_t b = f.size(0), t = f.size(1);
  const torch::Tensor height = f.narrow(2, kRootHeightFeature, 1);
  const torch::Tensor root =
      torch::cat({torch::zeros_like(height), height, torch::zeros_like(height)}, 2);
  const torch::Tensor joints = f.narrow(2, kJointFeatures, 3 * (kNumJoints - 1));
  return torch::cat({root, joints}, 2).view({b, t, kNumJoints, 3});
}

torch::Tensor FeatureDecoder::positions(const torch::Tensor& x, const torch::Tensor& start) const {
  checkFeatures(x, "FeatureDecoder::positions");
  const torch::Tensor f = denormalize(x);
  const int64_t b = f.size(0), t = f.size(1);
  torch::Tensor s = start.defined() ? start.to(f.dtype()) : torch::zeros({b, 3}, f.options());
  if (s.dim() != 2 || s.size(0) != b || s.size(1) != 3)
    throw std::runtime_error(
        "FeatureDecoder::positions: expected start of shape (B, 3) = x, z, "
        "heading, got " +
        c10::str(s.sizes()));
  // Heading after each row (inclusive cumsum of the yaw increments) and before it (exclusive).
  const torch::Tensor h0 = s.select(1, 2).unsqueeze(1);                                   // (B, 1)
  const torch::Tensor after = h0 + torch::cumsum(2.0 * f.select(2, kRootYawFeature), 1);  // (B, T)
  const torch::Tensor before = torch::cat({h0, after.narrow(1, 0, t - 1)}, 1);
  // rotateY(v, a) = (c vx + s vz, vy, -s vx + c vz), as core/vec3.h.
  const torch::Tensor vx = f.select(2, kRootVelocityFeature);
  const torch::Tensor vz = f.select(2, kRootVelocityFeature + 1);
  const torch::Tensor cb = torch::cos(before), sb = torch::sin(before);
  const torch::Tensor root_x = s.select(1, 0).unsqueeze(1) + torch::cumsum(cb * vx + sb * vz, 1);
  const torch::Tensor root_z = s.select(1, 1).unsqueeze(1) + torch::cumsum(-sb * vx + cb * vz, 1);
  // Joints: rotate the facing-frame x/z by the heading after the row, then add the root.
  const torch::Tensor local = localPositions(x);  // (B, T, 25, 3)
  const torch::Tensor lx = local.select(3, 0), ly = local.select(3, 1), lz = local.select(3, 2);
  const torch::Tensor ca = torch::cos(after).unsqueeze(2), sa = torch::sin(after).unsqueeze(2);
  const torch::Tensor wx = root_x.unsqueeze(2) + ca * lx + sa * lz;
  const torch::Tensor wz = root_z.unsqueeze(2) - sa * lx + ca * lz;
  return torch::stack({wx, ly, wz}, 3);
}

torch::Tensor boneLengths(const torch::Tensor& positions) {
  if (positions.dim() < 2 || positions.size(-1) != 3 || positions.size(-2) != kNumJoints)
    throw std::runtime_error("boneLengths: expected positions of shape (..., 25, 3), got " +
                             c10::str(positions.sizes()));
  const torch::Tensor& parents = parentIndex();
  const torch::Tensor child = positions.narrow(-2, 1, kNumBones);
  const torch::Tensor parent = positions.index_select(-2, parents.to(positions.device()));
  const torch::Tensor sq = (child - parent).pow(2).sum(-1);
  // clamp_min passes no gradient below the floor, so a zero-length bone gives 0, not NaN.
  return torch::sqrt(torch::clamp_min(sq, 1e-12));
}

torch::Tensor featureBoneLengths(const FeatureDecoder& decoder, const torch::Tensor& x) {
  return boneLengths(decoder.localPositions(x));
}

}  // namespace xmogen
