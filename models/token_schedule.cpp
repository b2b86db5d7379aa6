#include "models/token_schedule.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/rng.h"

namespace xmogen {

std::vector<int> maskedAfterIteration(int unknown, int iterations) {
  if (unknown < 0) throw std::invalid_argument("maskedAfterIteration: unknown must be >= 0");
  if (iterations < 1) {
    throw std::invalid_argument("maskedAfterIteration: iterations must be >= 1, got " +
                                std::to_string(iterations));
  }
  constexpr double kHalfPi = 1.57079632679489661923;
  std::vector<int> remaining(iterations + 1, 0);
  remaining[0] = unknown;
  for (int r = 1; r < iterations; ++r) {
    const double ratio = std::cos(kHalfPi * r / iterations);
    remaining[r] = static_cast<int>(std::floor(unknown * ratio));
  }
  // cos(pi/2) is 6e-17 in doubles, not 0: the last iteration unmasks everything by definition.
  remaining[iterations] = 0;
  return remaining;
}

std::vector<int> unmaskOrder(const std::vector<int>& unknown_positions, uint64_t seed) {
  std::vector<int> order = unknown_positions;
  Rng rng(seed);
  for (int i = static_cast<int>(order.size()) - 1; i > 0; --i) {
    std::swap(order[i], order[rng.below(i + 1)]);
  }
  return order;
}

std::vector<bool> tokensTouchedByFrames(int tokens, const FrameRange& frames) {
  if (tokens < 1) throw std::invalid_argument("tokensTouchedByFrames: tokens must be >= 1");
  if (frames.first < 0 || frames.last < frames.first || frames.last >= tokens * kFramesPerToken) {
    throw std::invalid_argument("tokensTouchedByFrames: frame range " +
                                std::to_string(frames.first) + ":" + std::to_string(frames.last) +
                                " is not inside [0, " + std::to_string(tokens * kFramesPerToken) +
                                ")");
  }
  std::vector<bool> touched(tokens, false);
  for (int t = frames.first / kFramesPerToken; t <= frames.last / kFramesPerToken; ++t) {
    touched[t] = true;
  }
  return touched;
}

std::vector<bool> TransitionLayout::known() const {
  std::vector<bool> known(total(), true);
  for (int i = 0; i < bridge_tokens; ++i) known[tokens_a + i] = false;
  return known;
}

FrameRange TransitionLayout::bridgeFrames() const {
  return {tokens_a * kFramesPerToken, (tokens_a + bridge_tokens) * kFramesPerToken - 1};
}

TransitionLayout transitionLayout(int tokens_a, int bridge_frames, int tokens_b) {
  if (tokens_a < 1 || tokens_b < 1) {
    throw std::invalid_argument("transitionLayout: clips A and B need at least one token each");
  }
  if (bridge_frames < 1) {
    throw std::invalid_argument("transitionLayout: bridge must be >= 1 frame, got " +
                                std::to_string(bridge_frames));
  }
  TransitionLayout layout;
  layout.tokens_a = tokens_a;
  layout.tokens_b = tokens_b;
  layout.bridge_tokens = (bridge_frames + kFramesPerToken - 1) / kFramesPerToken;
  return layout;
}

}  // namespace xmogen
