// Sampler requests for the two editing tasks of DESIGN §4 "Inference" at the token level; the
// frame-level surgery (pasting frames back bit-identical, root re-anchoring, bone-length
// blending) is core/clip_edit.h's, after the AE has decoded the result.
//
//  - Inpainting: a clip's AE latents (L, d) and a frame mask. The tokens whose 4-frame window
//    [4t, 4t + 3] overlaps the mask are generated; every other token is known and comes back bit
//    for bit (Sampler guarantee).
//  - Transition: A's tokens, then ceil(bridge_frames / 4) unknown bridge tokens, then B's tokens,
//    one sequence. M-Trans has a single T-pose token per sequence, so a transition between two
//    bodies must pick one (TransitionTpose). The default is A's: the bridge continues A, A's
//    body is one the model has seen (an average of two species' joint positions, a biped and a
//    quadruped say, is not a body at all), and the bone lengths are moved from A's to B's later,
//    per frame over the bridge, by blendBoneLengths + withBoneLengths (core/clip_edit.h). kMidpoint
//    (the mean of the two T-poses, metres) is there for two members of one species, kB to compare.
#pragma once

#include <torch/torch.h>

#include "models/sampler.h"
#include "models/token_schedule.h"

namespace xmogen {

// latents (L, d) raw AE latents of one clip; mask in frames inside [0, 4L); tpose (25, 3);
// text one row. std::invalid_argument naming the argument otherwise.
SampleRequests inpaintingRequest(const torch::Tensor& latents, const FrameRange& mask,
                                 const torch::Tensor& tpose, const TextFeatures& text);

enum class TransitionTpose { kA, kB, kMidpoint };

struct TransitionRequest {
  SampleRequests request;  // one row of layout.total() tokens
  TransitionLayout layout;
};

// latents_a (La, d), latents_b (Lb, d) of the same d; tpose_a, tpose_b (25, 3); text one row
// (the bridge's caption).
TransitionRequest transitionRequest(const torch::Tensor& latents_a, const torch::Tensor& latents_b,
                                    int bridge_frames, const torch::Tensor& tpose_a,
                                    const torch::Tensor& tpose_b, const TextFeatures& text,
                                    TransitionTpose tpose = TransitionTpose::kA);

}  // namespace xmogen
