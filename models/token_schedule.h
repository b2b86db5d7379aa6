// The token bookkeeping of the Sampler (DESIGN §4 "Inference"), free of LibTorch so it can be
// tested and reasoned about on its own:
//  - the cosine schedule of how many unknown tokens are still masked after each iteration;
//  - the random order in which a request's unknown tokens are unmasked (MARDM/MAR: one random
//    permutation per request, drawn once before the loop from the request's own seed);
//  - which tokens a frame mask touches (inpainting) and the token layout of a transition.
#pragma once

#include <cstdint>
#include <vector>

#include "core/clip_edit.h"

namespace xmogen {

// Frames per latent token: the AE's two stride-2 stages (models/motion_ae.h). Token t covers
// frames [4t, 4t + 3].
inline constexpr int kFramesPerToken = 4;

// remaining[r] for r = 0..iterations: unknown tokens still masked after iteration r, i.e.
// remaining[0] = unknown, remaining[r] = floor(unknown * cos(pi/2 * r / iterations)) for
// 0 < r < iterations, remaining[iterations] = 0. Iteration r (1-based) unmasks
// remaining[r-1] - remaining[r] tokens; that can be 0 when unknown < iterations (the Sampler then
// skips the iteration for that request). Requires unknown >= 0, iterations >= 1
// (std::invalid_argument otherwise).
std::vector<int> maskedAfterIteration(int unknown, int iterations);

// The order in which the unknown positions of one request are unmasked: a uniformly random
// permutation of `unknown_positions` (Fisher-Yates on core Rng, so it is the same on every
// platform) seeded by `seed` only. The first (unknown - remaining[r]) entries are known after
// iteration r.
std::vector<int> unmaskOrder(const std::vector<int>& unknown_positions, uint64_t seed);

// Tokens whose 4-frame window [4t, 4t + 3] overlaps `frames`: true = to be generated. `tokens`
// is the clip's token count (frames / 4); the range must lie inside [0, 4 * tokens)
// (std::invalid_argument otherwise).
std::vector<bool> tokensTouchedByFrames(int tokens, const FrameRange& frames);

// A transition A -> bridge -> B as one token sequence: A's tokens, `bridge_tokens` unknown
// tokens, B's tokens. known[i] is true for A's and B's tokens.
struct TransitionLayout {
  int tokens_a = 0, bridge_tokens = 0, tokens_b = 0;
  int total() const { return tokens_a + bridge_tokens + tokens_b; }
  std::vector<bool> known() const;
  // Frames of the bridge in the decoded clip, [4 * tokens_a, 4 * (tokens_a + bridge) - 1].
  FrameRange bridgeFrames() const;
};

// The bridge of `bridge_frames` frames rounds up to whole tokens (a bridge of 30 frames gets 8
// tokens = 32 frames). Requires tokens_a, tokens_b >= 1 and bridge_frames >= 1.
TransitionLayout transitionLayout(int tokens_a, int bridge_frames, int tokens_b);

}  // namespace xmogen
