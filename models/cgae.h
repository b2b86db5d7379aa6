// CGAE: the conditional graph VAE of X-MoGen Stage 1 (DESIGN §4), the species T-pose prior.
// q(z | b, c) and p(b | z, c) are graph convolutions over the 25-joint skeleton graph
// (models/skeleton_graph.h) with the bone lengths b as node features and the WordNet species
// vector c (core/species_condition.h, 256-d) given to every node: the encoder adds a projection
// of c (and the deviation of b from the species prior), the decoder reads c through a species
// kernel over the training species (setConditionAnchors: the part that makes unseen names work).
// Sampling z ~ N(0, I) gives an individual of the species, z = 0 its typical member; forward
// kinematics of the body plan's rest directions scaled by b̂ (core restPose) gives the T-pose.
//
// Units and parameterisation (why: bone lengths span 0.02 m to 2 m across the zoo, and tailless
// species have tail bones of exactly 0):
//  1. The decoder predicts log-lengths (log metres), normalised per bone by the training set's mean
//     and std of log-length (buffers log_mean / log_std, set by setBoneStatistics), so every
//     length is positive and a 5 cm error on a cat weighs as much as a 50 cm error on an elephant.
//  2. Mirror bones (left/right) are averaged in log space: every individual is symmetric.
//  3. Tail presence is a separate gate: one logit per sample, trained with binary cross-entropy on
//     has_tail, starting from the log-odds of the kernel-weighted share of tailed anchors.
//     Lengths in metres use a hard gate (tail bones are exactly 0 when p(tail) < 0.5),
//     matching the species table's rule that tail bones are 0 exactly for tailless species.
//  4. Loss (cgaeLoss): squared error of log-lengths summed over the bones that exist (a relative
//     error: (log b̂ - log b)^2 ≈ ((b̂ - b) / b)^2), plus tail_weight * BCE, plus beta * KL.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <torch/torch.h>

#include "core/gloss_body_cues.h"
#include "core/skeleton.h"
#include "core/species_condition.h"
#include "core/species_table.h"
#include "models/model_config.h"
#include "models/skeleton_graph.h"

namespace xmogen {

// What the decoder says about a batch.
struct CgaeDecoded {
  torch::Tensor log_bones;   // (B, 24) predicted log-lengths (log metres), tail bones included
  torch::Tensor tail_logit;  // (B,) logit of "this individual has a tail"
};

struct CgaeForward {
  CgaeDecoded decoded;
  torch::Tensor mu;      // (B, latent)
  torch::Tensor logvar;  // (B, latent)
};

struct CgaeLossTerms {
  torch::Tensor total;  // scalar: recon + tail_weight * tail + beta * kl
  torch::Tensor recon;  // sum over existing bones of squared log-length error, batch mean
  torch::Tensor tail;   // BCE of the tail gate, batch mean
  torch::Tensor kl;     // KL(q(z|b,c) || N(0, I)) summed over latent dims, batch mean
};

struct CgaeImpl : torch::nn::Module {
  // Parameters are initialised from `seed` with a private generator, so two models built with the
  // same config and seed are identical whatever else used torch's global generator.
  explicit CgaeImpl(const CgaeConfig& config, uint64_t seed = 0);

  // Per-bone statistics of log-length over the training individuals (bones that exist only).
  // log_mean, log_std: (24,), std > 0. Stored as buffers so a saved model keeps them.
  void setBoneStatistics(const torch::Tensor& log_mean, const torch::Tensor& log_std);

  // The decoder reads c through a species kernel over anchors a_k, the training species'
  // condition vectors (K, 256) with their reference bones (K, 24, metres):
  //   phi(c) = one-hot of the anchor identical to c (cos > 1 - 1e-5) when there is one,
  //            else (1 - shrink) softmax_k(tau * c . a_k) + shrink / K;
  // and every node gets the phi-mixed anchors' normalised log-length of its bone and the
  // phi-weighted share of anchors with a tail. The network predicts a correction to that prior
  // (zero at initialisation) and the within-species variation from z. Why: with 60 species in a
  // 256-d space a decoder that reads c directly memorises each species through its own leaf
  // synset and extrapolates arbitrarily for a new one (measured: it mapped the held-out okapi
  // onto giraffe, worse than the mean species). Kernel regression in WordNet space blends a new
  // name's relatives instead, while a seen name gets its own anchor exactly. (With the width
  // chosen honestly, by leave-one-species-out, the blend for okapi is still mostly giraffe:
  // see tests/models/cgae_test.cpp; the body cues below are what shrink it to an okapi.) tau sets
  // the kernel width (cosine 0.9 vs 0.7 -> weight ratio exp(0.2 tau)); shrink in [0, 1] pulls a new
  // name's blend toward the mean of all anchors (shrinkage of the kernel estimate: a new name whose
  // closest relative is misleading still lands near an average animal). trainCgae chooses both by
  // leave-one-species-out (cgae_training.h).
  //
  // Body cues (core/gloss_body_cues.h): WordNet says who a new name's relatives are, not that the
  // okapi is much smaller than the giraffe it sits next to, with a much shorter neck; its
  // definition often does. With the anchors' cues g_k (K, 4: size, neck, legs, tail) and a weight
  // alpha_d per cue, a condition given with its own cues g gets the log-length of every bone that
  // cue d is about (bodyCueAppliesTo: size all bones, neck the neck, ...) shifted by
  // alpha_d * (g_d - phi(c) . g_k,d): a longer neck than its relatives' when its gloss says so more
  // than theirs do. A seen name (an exact anchor) is never shifted; a condition given without
  // cues gets no shift. The alphas are chosen by leave-one-species-out with tau and shrink
  // (cgae_training.h); alpha_d = 0 turns cue d off.
  // Call after setBoneStatistics. Until called the decoder ignores c.
  void setConditionAnchors(const torch::Tensor& anchors, const torch::Tensor& anchor_bones,
                           double tau, double shrink = 0.0, const torch::Tensor& anchor_cues = {},
                           const BodyCues& cue_alphas = {});
  // Zero anchors of the given count, so that a saved model with that many anchors loads into this
  // one (Bundle::loadInto checks shapes; the count is dim 0 of the saved tensor "anchors").
  void reserveAnchors(int64_t count);
  // phi(c): (B, K) kernel weights over the anchors; (B, 0) when no anchors are set.
  torch::Tensor conditionKernel(const torch::Tensor& c) const;
  // The same, with `seen` set to (B, 1) bool: the rows whose c is an anchor's (a seen name).
  torch::Tensor conditionKernel(const torch::Tensor& c, torch::Tensor* seen) const;
  // phi(c) @ anchor prior: (B, 25) = [tail share, normalised log-length of bones 1..24], with
  // the body-cue shift when `cue` (B, 4) is given (undefined = no shift).
  torch::Tensor speciesPrior(const torch::Tensor& c, const torch::Tensor& cue = {}) const;

  // q(z | b, c). bones (B, 24) metres (tail bones 0 for tailless individuals), c (B, 256).
  // Returns {mu, logvar}, each (B, latent). `cue` (B, 4) as speciesPrior, everywhere below.
  std::pair<torch::Tensor, torch::Tensor> encode(const torch::Tensor& bones, const torch::Tensor& c,
                                                 const torch::Tensor& cue = {});
  // p(b | z, c). z (B, latent), c (B, 256).
  CgaeDecoded decode(const torch::Tensor& z, const torch::Tensor& c, const torch::Tensor& cue = {});
  // Encode, reparameterise with noise from `generator` (z = mu when eval()), decode.
  CgaeForward forward(const torch::Tensor& bones, const torch::Tensor& c,
                      c10::optional<at::Generator> generator = c10::nullopt,
                      const torch::Tensor& cue = {});
  // Metres with the hard tail gate (rule 3). (B, 24).
  torch::Tensor bonesInMetres(const CgaeDecoded& decoded) const;

  // Bone lengths (B, 24, metres) of individuals: c (256) or (B, 256), z (latent) or (B, latent),
  // broadcast against each other. z = 0 is the typical member. No gradient. `cue`: the name's
  // body cues ((4) or (B, 4)), or undefined / nullopt for none.
  torch::Tensor sample(const torch::Tensor& c, const torch::Tensor& z,
                       const torch::Tensor& cue = {});
  BoneLengths sampleBones(const std::vector<float>& c, const std::vector<float>& z = {},
                          std::optional<BodyCues> cues = std::nullopt);

  // T-pose positions (25 joints, metres, floor at y = 0) of the individual z (empty = z = 0).
  std::array<Vec3, kNumJoints> tpose(const std::vector<float>& c, BodyPlan plan,
                                     const std::vector<float>& z = {},
                                     std::optional<BodyCues> cues = std::nullopt);
  // Same for a name resolved by resolveSpecies (a table species or any WordNet animal/person).
  // Throws UnknownSpeciesName with suggestions for a name WordNet cannot resolve.
  std::array<Vec3, kNumJoints> tpose(std::string_view name, const std::vector<float>& z = {});

  int latentDim() const { return config_.latent; }
  const CgaeConfig& config() const { return config_; }

  CgaeConfig config_;
  torch::nn::Linear enc_input_{nullptr}, enc_cond_{nullptr}, enc_out_{nullptr};
  torch::nn::ModuleList enc_layers_{nullptr};
  torch::nn::Linear dec_identity_{nullptr}, dec_latent_{nullptr};
  torch::Tensor anchors_;        // (K, 256) buffer
  torch::Tensor anchor_prior_;   // (K, 25) buffer: normalised log-lengths per node, tail flag
  torch::Tensor kernel_tau_;     // scalar buffer
  torch::Tensor kernel_shrink_;  // scalar buffer
  torch::Tensor anchor_cue_;     // (K, 4) buffer: the anchors' body cues
  torch::Tensor cue_alpha_;      // (4,) buffer: log-length shift per unit of cue difference
  torch::Tensor cue_bones_;      // (4, 24) constant: 1 where cue d is about bone b
  torch::nn::Linear dec_prior_{nullptr};
  torch::nn::ModuleList dec_layers_{nullptr};
  torch::nn::Linear dec_length_{nullptr}, dec_tail_{nullptr};
  torch::Tensor identity_;            // (25, jointIdentityDim()) buffer
  torch::Tensor mirror_;              // (24,) int64 buffer
  torch::Tensor log_mean_, log_std_;  // (24,) buffers
};
TORCH_MODULE(Cgae);

// Bones that exist: 1 where the length is > 0 (tail bones of tailless individuals are 0). (B, 24)
torch::Tensor existingBoneMask(const torch::Tensor& bones);

// L = recon + tail_weight * BCE + beta * KL (rules 4 above). bones (B, 24) metres; has_tail (B,)
// in {0, 1}.
CgaeLossTerms cgaeLoss(const CgaeForward& out, const torch::Tensor& bones,
                       const torch::Tensor& has_tail, double beta, double tail_weight);

// A species name resolved for the CGAE.
struct ResolvedSpecies {
  std::string name;              // as asked
  const Species* table_entry;    // the table row when the name is one (id, display name, lemma)
  std::vector<float> condition;  // c (256), from the row's WordNet lemma or from the name itself
  BodyCues cues{};               // the gloss body cues of the same sense (core/gloss_body_cues.h)
  BodyPlan plan;                 // the row's plan, else that of the most similar row by c
  std::string plan_source;       // id of the row the plan comes from
};

// Matches id, display name and WordNet lemma case-insensitively (spaces, hyphens, underscores
// alike); otherwise the name goes through WordNet. Throws UnknownSpeciesName (suggestions from
// the table's names) when WordNet has no animal or person of that name.
ResolvedSpecies resolveSpecies(std::string_view name, const SpeciesTable& table = builtinSpecies());

// One T-pose of `xmogen tpose --species NAME --samples K`.
struct TposeSample {
  std::vector<float> z;                   // latent used (all 0 for the typical member)
  BoneLengths bones{};                    // metres
  std::array<Vec3, kNumJoints> joints{};  // T-pose, metres, floor at y = 0
};

// K T-poses of a species: the typical member (z = 0) first when include_typical, then draws of
// z ~ N(0, temperature^2 I) from `seed` (same seed, same poses). Throws UnknownSpeciesName for a
// name WordNet cannot resolve, std::invalid_argument for count < 1 or temperature < 0.
std::vector<TposeSample> sampleTposes(Cgae& model, std::string_view name, int count, uint64_t seed,
                                      bool include_typical = true, double temperature = 1.0,
                                      const SpeciesTable& table = builtinSpecies());

}  // namespace xmogen
