// The inference loop of X-MoGen stage 2 (DESIGN §4 "Inference"): masked generation of latent
// tokens with M-Trans and the flow head, classifier-free guidance, inpainting and transitions
// (known tokens are simply never masked).
//
// One generation of a batch of B requests:
//  1. Text memory once: TextMemory::concat(encodeText(text), nullText(B)), the conditional rows
//     then the unconditional ones; every iteration reuses it.
//  2. Every request's unknown positions start as [M]. Before the loop each request draws, from
//     its own seed only, (a) a random unmasking order (a permutation of its unknown positions,
//     token_schedule.h unmaskOrder, as in MAR/MARDM) and (b) its initial noise, one (L_b, d)
//     standard-normal block indexed by token position, so token i's noise does not depend on
//     when it is unmasked, on the batch size or on the other requests.
//  3. R iterations on the cosine schedule (token_schedule.h maskedAfterIteration). Iteration r:
//     one hidden() pass over the 2B rows [cond; uncond] (B rows when omega == 1, where the
//     guided velocity is exactly the conditional one), then for only the positions chosen this
//     iteration the head's ODE from tau = 0 (noise * temperature) to tau = 1 in N Euler or
//     Heun steps, each evaluation one call of the head's inference path (FlowHeadInference:
//     condition projections once per iteration, time MLP once per call) on both halves
//     together, guided as v = v_u + omega * (v_c - v_u) (omega per request and iteration under
//     a linear guidance schedule). The results become known tokens.
//  4. Under c10::InferenceMode with the generator in eval mode (its previous mode is restored).
//
// Guarantees:
//  - Determinism: the same generator, requests, options and seeds give bit-identical tokens and
//    latents on the same build and thread count (all randomness is core Rng; LibTorch's kernels
//    are deterministic on CPU for a fixed thread count).
//  - Batch independence: request b's randomness (order and noise) depends only on its own seed,
//    which is requestSeed(options.seed, b) = options.seed + b unless SampleRequests::seeds gives
//    it explicitly; so request b of a batch run with seed s is the same computation as a single
//    run with seed s + b. Its output then agrees to float rounding only (BLAS blocking of a
//    larger batch may sum in another order); tests measure the difference.
//  - Known tokens: latents at known positions are the input latents, bit for bit.
#pragma once

#include <torch/torch.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "models/generator.h"
#include "models/model_config.h"
#include "models/text_encoder.h"

namespace xmogen {

enum class OdeSolver { kEuler, kHeun };
// "euler" | "heun"; std::invalid_argument naming the value otherwise.
OdeSolver parseOdeSolver(const std::string& name);
const char* odeSolverName(OdeSolver solver);

// How the guidance weight moves over the iterations. Constant: omega at every iteration. Linear
// (MAR's "linear" CFG schedule, Li et al. 2024): the tokens chosen at iteration r are guided
// with 1 + (omega - 1) * k_r / L, k_r the request's tokens known after r (given ones included) of
// its L, so the first tokens, which fix the motion's layout, are sampled nearly unguided (more
// varied) and the last ones, filled in around them, at the full weight.
enum class GuidanceSchedule { kConstant, kLinear };
// "constant" | "linear"; std::invalid_argument naming the value otherwise.
GuidanceSchedule parseGuidanceSchedule(const std::string& name);
const char* guidanceScheduleName(GuidanceSchedule schedule);
// The weight of the tokens chosen at an iteration after which `known` of `length` are known.
double scheduledGuidance(double omega, GuidanceSchedule schedule, int64_t known, int64_t length);

// Validity rules (validate() throws std::invalid_argument naming the field):
//  1. iterations >= 1, ode_steps >= 1;  2. guidance in [0, kMaxGuidance], temperature in
//  [0, kMaxTemperature]. Beyond those the head's velocities grow without bound and the decoded
//  motion overflows to NaN (guidance 1e10, temperature 1e8 did), where no setting of use lies.
struct SamplerOptions {
  int iterations = 10;  // R
  int ode_steps = 8;    // N: head ODE steps per token
  OdeSolver solver = OdeSolver::kHeun;
  static constexpr double kMaxGuidance = 100, kMaxTemperature = 10;
  double guidance = 3.0;  // omega; 1 = conditional only (no unconditional pass), 0 = unconditional
  double temperature = 1.0;  // scale of the initial noise at tau = 0
  GuidanceSchedule guidance_schedule = GuidanceSchedule::kConstant;
  uint64_t seed = 0;
  static SamplerOptions fromConfig(const SampleConfig& config);
  void validate() const;
};

// The seed of request `index` of a batch run with `seed`.
inline uint64_t requestSeed(uint64_t seed, int64_t index) {
  return seed + static_cast<uint64_t>(index);
}

// A batch of B requests. Requests of different lengths share one padded L = max(tokens).
// Validity rules (Sampler::sample throws std::invalid_argument naming the field):
//  1. tokens has B >= 1 entries, each >= 1;  2. tpose is (B, 25, 3) float;
//  3. text has B rows;  4. known and known_latents are both given or both undefined; known is
//     (B, L) bool, known_latents (B, L, d) float AE latents (not normalised);
//  5. seeds is empty or has B entries.
struct SampleRequests {
  std::vector<int64_t> tokens;  // L_b = frames_b / 4
  torch::Tensor tpose;          // (B, 25, 3) metres
  TextFeatures text;            // B rows
  torch::Tensor known;          // (B, L) bool, true = keep known_latents there (optional)
  torch::Tensor known_latents;  // (B, L, d) raw AE latents (optional)
  std::vector<uint64_t> seeds;  // per-request seeds (optional; default requestSeed(seed, b))
};

struct SampleResult {
  torch::Tensor tokens;    // (B, L, d) normalised latents; zero at padding
  torch::Tensor latents;   // (B, L, d) denormalised; the input latents at known positions
  torch::Tensor valid;     // (B, L) bool, false at padding
  bool cancelled = false;  // true: stopped early; tokens/latents hold what was generated so far
  int iterations_run = 0;
};

// After iteration `iteration` (1-based) of `iterations`: tokens (B, L, d) normalised so far and
// masked (B, L) bool (still unknown, zero in tokens). The tensors are the sampler's own: clone
// them to keep them past the call. Runs on the sampling thread.
struct SampleProgress {
  int iteration = 0, iterations = 0;
  const torch::Tensor& tokens;
  const torch::Tensor& masked;
};
using SampleCallback = std::function<void(const SampleProgress&)>;

// v(z_tau, tau) of a batch of tokens z (N, d) at one time tau.
using VelocityField = std::function<torch::Tensor(const torch::Tensor& z, double tau)>;

// Integrates dz/dtau = v from tau = 0 (z0) to tau = 1 in `steps` equal steps. Euler: one
// evaluation per step (exact for a constant field). Heun (explicit trapezoid): two per step,
// z' = z + dt v(z, t), z <- z + dt/2 (v(z, t) + v(z', t + dt)) (exact for fields affine in tau).
torch::Tensor integrateFlow(const VelocityField& velocity, const torch::Tensor& z0, int steps,
                            OdeSolver solver);

// The guided head velocity of N tokens: one velocity() call on [cond; uncond] rows,
// v_u + omega * (v_c - v_u). h_uncond undefined (or omega == 1): v_c alone, one call on N rows.
torch::Tensor guidedVelocity(XMoGenGeneratorImpl& generator, const torch::Tensor& z, double tau,
                             const torch::Tensor& h_cond, const torch::Tensor& h_uncond,
                             double omega);

class Sampler {
 public:
  Sampler(XMoGenGenerator generator, SamplerOptions options);

  const SamplerOptions& options() const { return options_; }

  // `cancel`, when given, is polled before every iteration (cooperative cancel from a UI
  // thread); a cancelled result says so.
  SampleResult sample(const SampleRequests& requests, const SampleCallback& on_iteration = {},
                      const std::atomic<bool>* cancel = nullptr) const;

 private:
  XMoGenGenerator generator_;
  SamplerOptions options_;
};

}  // namespace xmogen
