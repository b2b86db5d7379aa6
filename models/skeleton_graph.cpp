#include "models/skeleton_graph.h"

#include <algorithm>
#include <array>

#include "core/gloss_body_cues.h"

namespace xmogen {

namespace {

// Kind of a joint: the smaller index of the joint and its mirror, renumbered densely.
struct JointKinds {
  std::array<int, kNumJoints> kind{};
  int count = 0;
};

const JointKinds& jointKinds() {
  static const JointKinds kinds = [] {
    JointKinds k;
    std::array<int, kNumJoints> first{};
    first.fill(-1);
    for (int j = 0; j < kNumJoints; ++j) {
      const int representative = std::min(j, jointTable()[j].mirror);
      if (first[representative] < 0) first[representative] = k.count++;
      k.kind[j] = first[representative];
    }
    return k;
  }();
  return kinds;
}

int treeDepth(int joint) {
  int depth = 0;
  for (int j = joint; parentOf(j) >= 0; j = parentOf(j)) ++depth;
  return depth;
}

// Left joints are the ones whose name starts with "left_"; the table has no other side marker.
float sideOf(int joint) {
  const int mirror = jointTable()[joint].mirror;
  if (mirror == joint) return 0.0f;
  return std::string_view(jointName(joint)).rfind("left_", 0) == 0 ? 1.0f : -1.0f;
}

}  // namespace

torch::Tensor skeletonAdjacency() {
  auto a = torch::eye(kNumJoints, torch::kFloat32);
  for (int j = 0; j < kNumJoints; ++j) {
    const int p = parentOf(j);
    if (p < 0) continue;
    a[j][p] = 1.0f;
    a[p][j] = 1.0f;
  }
  const auto inv_sqrt_degree = a.sum(1).rsqrt();
  return inv_sqrt_degree.unsqueeze(1) * a * inv_sqrt_degree.unsqueeze(0);
}

int jointKindCount() { return jointKinds().count; }

int jointIdentityDim() { return jointKindCount() + kJointIdentityExtra; }

torch::Tensor jointIdentityFeatures() {
  const JointKinds& kinds = jointKinds();
  int max_depth = 1;
  for (int j = 0; j < kNumJoints; ++j) max_depth = std::max(max_depth, treeDepth(j));
  auto f = torch::zeros({kNumJoints, jointIdentityDim()}, torch::kFloat32);
  for (int j = 0; j < kNumJoints; ++j) {
    f[j][kinds.kind[j]] = 1.0f;
    f[j][kinds.count] = sideOf(j);
    f[j][kinds.count + 1] = static_cast<float>(treeDepth(j)) / static_cast<float>(max_depth);
  }
  return f;
}

torch::Tensor tailBoneMask() {
  auto m = torch::zeros({kNumBones}, torch::kFloat32);
  for (int j : {kTail1, kTail2, kTail3}) m[j - 1] = 1.0f;
  return m;
}

torch::Tensor bodyCueBoneMask() {
  auto m = torch::zeros({kNumBodyCues, kNumBones}, torch::kFloat32);
  for (int d = 0; d < kNumBodyCues; ++d)
    for (int b = 0; b < kNumBones; ++b)
      if (bodyCueAppliesTo(d, b)) m[d][b] = 1.0f;
  return m;
}

torch::Tensor mirrorBoneIndex() {
  auto idx = torch::empty({kNumBones}, torch::kInt64);
  for (int j = 1; j < kNumJoints; ++j) idx[j - 1] = jointTable()[j].mirror - 1;
  return idx;
}

torch::Tensor bonesToNodes(const torch::Tensor& bones) {
  TORCH_CHECK(bones.dim() == 2 && bones.size(1) == kNumBones,
              "bonesToNodes: expected (B, 24) bone values, got ", bones.sizes());
  return torch::cat({torch::zeros({bones.size(0), 1}, bones.options()), bones}, 1);
}

torch::Tensor nodesToBones(const torch::Tensor& nodes) {
  TORCH_CHECK(nodes.dim() == 2 && nodes.size(1) == kNumJoints,
              "nodesToBones: expected (B, 25) node values, got ", nodes.sizes());
  return nodes.slice(1, 1, kNumJoints);
}

GraphConvImpl::GraphConvImpl(int in_features, int out_features)
    : residual_(in_features == out_features) {
  linear_ = register_module("linear", torch::nn::Linear(in_features, out_features));
  norm_ =
      register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({out_features})));
  adjacency_ = register_buffer("adjacency", skeletonAdjacency());
}

torch::Tensor GraphConvImpl::forward(const torch::Tensor& h) {
  TORCH_CHECK(h.dim() == 3 && h.size(1) == kNumJoints,
              "GraphConv: expected (B, 25, features), got ", h.sizes());
  // Â h mixes each joint with its parent and children; the Linear then acts per node.
  const auto out = torch::silu(norm_(linear_(torch::matmul(adjacency_, h))));
  return residual_ ? h + out : out;
}

}  // namespace xmogen
