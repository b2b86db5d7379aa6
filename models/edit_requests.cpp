#include "models/edit_requests.h"

#include <stdexcept>
#include <string>

#include "core/skeleton.h"

namespace xmogen {
namespace {

void requireLatents(const torch::Tensor& latents, const char* name) {
  if (!latents.defined() || latents.dim() != 2 || latents.size(0) < 1) {
    throw std::invalid_argument(std::string(name) + ": expected (L, d) latents with L >= 1");
  }
}

void requireTpose(const torch::Tensor& tpose, const char* name) {
  if (!tpose.defined() || tpose.dim() != 2 || tpose.size(0) != kNumJoints || tpose.size(1) != 3) {
    throw std::invalid_argument(std::string(name) + ": expected a (25, 3) T-pose");
  }
}

void requireOneText(const TextFeatures& text) {
  if (!text.sentence.defined() || text.sentence.size(0) != 1) {
    throw std::invalid_argument("text: expected one caption's features");
  }
}

}  // namespace

SampleRequests inpaintingRequest(const torch::Tensor& latents, const FrameRange& mask,
                                 const torch::Tensor& tpose, const TextFeatures& text) {
  requireLatents(latents, "latents");
  requireTpose(tpose, "tpose");
  requireOneText(text);
  const int64_t length = latents.size(0);
  const std::vector<bool> touched = tokensTouchedByFrames(static_cast<int>(length), mask);
  torch::Tensor known = torch::ones({1, length}, torch::kBool);
  for (int64_t t = 0; t < length; ++t) known[0][t] = !touched[t];
  SampleRequests r;
  r.tokens = {length};
  r.tpose = tpose.unsqueeze(0);
  r.text = text;
  r.known = known;
  r.known_latents = latents.unsqueeze(0);
  return r;
}

TransitionRequest transitionRequest(const torch::Tensor& latents_a, const torch::Tensor& latents_b,
                                    int bridge_frames, const torch::Tensor& tpose_a,
                                    const torch::Tensor& tpose_b, const TextFeatures& text,
                                    TransitionTpose tpose) {
  requireLatents(latents_a, "latents_a");
  requireLatents(latents_b, "latents_b");
  if (latents_a.size(1) != latents_b.size(1)) {
    throw std::invalid_argument("latents_b: expected the latent width of latents_a (" +
                                std::to_string(latents_a.size(1)) + ")");
  }
  requireTpose(tpose_a, "tpose_a");
  requireTpose(tpose_b, "tpose_b");
  requireOneText(text);
  TransitionRequest out;
  out.layout = transitionLayout(static_cast<int>(latents_a.size(0)), bridge_frames,
                                static_cast<int>(latents_b.size(0)));
  const int64_t d = latents_a.size(1), bridge = out.layout.bridge_tokens;
  const torch::Tensor latents = torch::cat(
      {latents_a.to(torch::kFloat), torch::zeros({bridge, d}), latents_b.to(torch::kFloat)});
  const std::vector<bool> known = out.layout.known();
  torch::Tensor known_t = torch::zeros({1, out.layout.total()}, torch::kBool);
  for (int t = 0; t < out.layout.total(); ++t) known_t[0][t] = static_cast<bool>(known[t]);
  const torch::Tensor pose = tpose == TransitionTpose::kA   ? tpose_a
                             : tpose == TransitionTpose::kB ? tpose_b
                                                            : 0.5 * (tpose_a + tpose_b);
  out.request.tokens = {out.layout.total()};
  out.request.tpose = pose.to(torch::kFloat).unsqueeze(0);
  out.request.text = text;
  out.request.known = known_t;
  out.request.known_latents = latents.unsqueeze(0);
  return out;
}

}  // namespace xmogen
