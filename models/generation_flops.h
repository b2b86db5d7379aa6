// FLOPs of one generation (`xmogen bench generate`), counted from the model's shapes as
// 2 x multiply-adds of the matrix products (Linear layers and attention's QK^T and AV). Norms,
// activations, softmax and the solver's vector updates are left out (O(width) per row against
// O(width^2)). The AE decoder is NOT included: it runs once per motion after the loop and is
// counted by whoever times it.
//
// Shapes (models/generator.cpp, mtrans_block.cpp, flow_head.cpp): W = mtrans.width,
// F = mtrans.ffn, S = L + 1 (T-pose token; L without it), M = 1 + text_len memory entries
// (s and the words; 1 with use_words false), D = text width, d = ae.latent, Wh = flow.width,
// nb = flow.blocks, Tf = 256 time frequencies.
//   text memory, once:   layers * 2 * D * W * (M + 1 if guided)      [K and V of cond + null]
//   one hidden() row:    L*d*W + 76*W [T-pose] + layers * (6*S*W^2 + 2*S^2*W + 2*S*M*W + 2*S*W*F)
//   one head evaluation: Wh*(2d + W + Tf) + Wh^2 * (1 + 5*nb + 2)     [per token]
//   total MACs = text + P * halves * hidden + L * E * halves * head,
// with halves = 2 (CFG: cond + uncond rows; 1 when guidance == 1), P = iterations that unmask at
// least one token (all of them when L >= R), E = ode_steps (Euler) or 2 * ode_steps (Heun).
// The null half attends over the same padded M columns (TextMemory::concat), hence S*M for both.
#pragma once

#include <cstdint>

#include "models/model_config.h"

namespace xmogen {

struct GenerationFlops {
  double text = 0;         // text memory projections, once per generation
  double transformer = 0;  // all hidden() passes
  double head = 0;         // all flow-head evaluations
  double total() const { return text + transformer + head; }
};

// One request of `tokens` latent tokens (frames / 4) and `text_len` caption words, sampled with
// config.sample (R, N, solver, guidance) and text width config.text.width (pass text_width for
// a TorchScript tower of another width). Requires tokens >= 1, text_len >= 0.
GenerationFlops generationFlopsBreakdown(const ModelConfig& config, int64_t tokens,
                                         int64_t text_len, int64_t text_width = 0);
inline double generationFlops(const ModelConfig& config, int64_t tokens, int64_t text_len) {
  return generationFlopsBreakdown(config, tokens, text_len).total();
}

}  // namespace xmogen
