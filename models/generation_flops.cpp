#include "models/generation_flops.h"

#include <stdexcept>

#include "core/skeleton.h"
#include "models/token_schedule.h"

namespace xmogen {

GenerationFlops generationFlopsBreakdown(const ModelConfig& config, int64_t tokens,
                                         int64_t text_len, int64_t text_width) {
  if (tokens < 1) throw std::invalid_argument("generationFlops: tokens must be >= 1");
  if (text_len < 0) throw std::invalid_argument("generationFlops: text_len must be >= 0");
  const SampleConfig& s = config.sample;
  if (s.solver != "euler" && s.solver != "heun") {
    throw std::invalid_argument("generationFlops: sample.solver must be euler or heun");
  }
  const double w = config.mtrans.width, f = config.mtrans.ffn, layers = config.mtrans.layers;
  const double d = config.ae.latent, wh = config.flow.width, nb = config.flow.blocks;
  const double text_d = text_width > 0 ? text_width : config.text.width;
  constexpr double kTimeFrequencies = 256;             // models/flow_head.cpp
  constexpr double kTposeInputs = 3 * kNumJoints + 1;  // pelvis-relative joints / height, log h
  const double l = static_cast<double>(tokens);
  const double seq = l + (config.mtrans.use_tpose ? 1 : 0);
  const double memory = 1 + (config.mtrans.use_words ? static_cast<double>(text_len) : 0);
  const bool guided = s.guidance != 1.0;
  const double halves = guided ? 2 : 1;

  // Cross mode: per block, K/V of the text memory once per generation; per pass, self-attention
  // (QKV + out: 4 w^2), cross-attention (Q + out: 2 w^2, scores and mix over the memory).
  // AdaLN mode (the MARDM-like baseline): per block, 6 modulations of w from s once per
  // generation and half; no cross-attention in the passes.
  const bool adaln = config.mtrans.text_mode == "adaln";
  const double text_macs = adaln ? layers * 6 * text_d * w * halves
                                 : layers * 2 * text_d * w * (memory + (guided ? 1 : 0));
  const double attention_macs = adaln ? 4 * seq * w * w + 2 * seq * seq * w
                                      : 6 * seq * w * w + 2 * seq * seq * w + 2 * seq * memory * w;
  const double hidden_macs = l * d * w + (config.mtrans.use_tpose ? kTposeInputs * w : 0) +
                             layers * (attention_macs + 2 * seq * w * f);
  const double head_macs = wh * (2 * d + w + kTimeFrequencies) + wh * wh * (1 + 5 * nb + 2);

  // The Sampler skips an iteration that unmasks nothing (possible when tokens < iterations).
  const std::vector<int> remaining = maskedAfterIteration(static_cast<int>(tokens), s.iterations);
  int passes = 0;
  for (int r = 1; r <= s.iterations; ++r) passes += remaining[r - 1] > remaining[r] ? 1 : 0;
  const double evaluations = (s.solver == "heun" ? 2.0 : 1.0) * s.ode_steps;

  GenerationFlops out;
  out.text = 2 * text_macs;
  out.transformer = 2 * passes * halves * hidden_macs;
  out.head = 2 * l * evaluations * halves * head_macs;
  return out;
}

}  // namespace xmogen
