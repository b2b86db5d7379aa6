// The 25-joint skeleton as a graph for the CGAE (DESIGN §4, Stage 1): the normalised adjacency
// and the node features that let graph convolutions tell the joints apart, built from the one
// topology table in core/skeleton.h (no joint index is written here).
//
// Nodes are joints; node j > 0 carries bone j-1 (parent(j) -> j), the root carries no bone. The
// bone-length channel is filled by the model (it chooses the units: log-lengths for the CGAE);
// this file only moves values between the 24-bone layout and the 25-node layout.
#pragma once

#include <torch/torch.h>

#include "core/skeleton.h"

namespace xmogen {

// Â = D^-1/2 (A + I) D^-1/2 of the joint tree (A symmetric: parent <-> child), float32 (25, 25).
// The self loop keeps a node's own value in each convolution; the symmetric normalisation keeps
// the spectrum in [-1, 1] so stacked layers neither explode nor vanish at the high-degree
// joints (pelvis: 4 neighbours with the tail, spine3: 3).
torch::Tensor skeletonAdjacency();

// Which joint is which, the same for every body plan (so the decoder needs only z and c):
//  [0, kJointKinds)       one-hot of the joint kind, left and right merged (left_hip and
//                         right_hip are one kind: mirror bones share weights through it);
//  [kJointKinds]          side: +1 left, -1 right, 0 midline;
//  [kJointKinds + 1]      tree depth / max depth (root 0), a coarse position along the chain.
// Merging mirror joints is a deliberate prior: animals are bilaterally symmetric, and the model
// additionally averages mirror bones at its output (see Cgae).
int jointKindCount();
constexpr int kJointIdentityExtra = 2;
int jointIdentityDim();  // jointKindCount() + kJointIdentityExtra
// float32 (25, jointIdentityDim()).
torch::Tensor jointIdentityFeatures();

// 1 for the tail bones (joints tail1..tail3, bone index j-1), 0 elsewhere; float32 (24,).
torch::Tensor tailBoneMask();
// 1 where body cue d (core/gloss_body_cues.h) is about bone b, 0 elsewhere; float32 (4, 24).
torch::Tensor bodyCueBoneMask();
// Bone index of each bone's mirror partner (itself for midline bones); int64 (24,).
torch::Tensor mirrorBoneIndex();

// (B, 24) per-bone values -> (B, 25) per-node values with 0 at the root.
torch::Tensor bonesToNodes(const torch::Tensor& bones);
// (B, 25) per-node values -> (B, 24) per-bone values (drops the root).
torch::Tensor nodesToBones(const torch::Tensor& nodes);

// One graph convolution with a residual path: h' = h + act(LayerNorm(Â h W + b)) when the widths
// match, act(LayerNorm(Â h W + b)) otherwise. Input (B, 25, in), output (B, 25, out). The adjacency
// is a buffer (saved with the module, never trained).
struct GraphConvImpl : torch::nn::Module {
  GraphConvImpl(int in_features, int out_features);
  torch::Tensor forward(const torch::Tensor& h);

  torch::nn::Linear linear_{nullptr};
  torch::nn::LayerNorm norm_{nullptr};
  torch::Tensor adjacency_;
  bool residual_ = false;
};
TORCH_MODULE(GraphConv);

}  // namespace xmogen
