// Training and evaluation of the CGAE (models/cgae.h) on the species table.
//
// The data are species rows, one reference skeleton each; a VAE needs a distribution, so every
// draw is an individual of a species (sampleIndividual): overall size ~ N(1, scale_sd) and each
// bone (mirror pairs together, individuals stay symmetric) ~ N(1, bone_sd) around the reference.
// Everything is deterministic for a seed: data from core Rng, initialisation and reparameterisation
// noise from private torch generators.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.h"
#include "core/species_table.h"
#include "models/cgae.h"

namespace xmogen {

struct CgaeTrainingOptions {
  int steps = 300;
  int batch = 64;    // individuals per step
  double lr = 5e-3;  // AdamW, cosine-annealed to 0
  double weight_decay = 1e-4;
  double grad_clip = 1.0;    // global norm
  double beta = 1e-3;        // KL weight (pass CgaeConfig::beta to follow the config)
  double tail_weight = 0.1;  // weight of the tail gate's BCE
  // Weight of the typical-member term: the decoder at z = 0 is also fitted to the individual
  // (log-space squared error), so z = 0 decodes the species' geometric-mean member. Without it
  // the encoder is free to put species identity into z (it sees the bones) and z = 0 decodes
  // some average animal rather than the species asked for.
  double typical_weight = 1.0;
  double scale_sd = 0.05;  // within-species overall size variation (fraction)
  double bone_sd = 0.03;   // within-species per-bone variation (fraction)
  // The decoder's species kernel (Cgae::setConditionAnchors): width tau and shrinkage toward the
  // mean anchor. kernel_tau <= 0 / kernel_shrink < 0 = choose it by leave-one-species-out over the
  // training species alone (chooseSpeciesKernel), by the error the held-out test measures (mean
  // absolute bone error in metres of the typical member). The held-out species play no part.
  // History: an earlier default of tau = 8 had been picked while looking at the five held-out
  // species; it is gone. The honest choice on the shipped table is tau = 20, shrink = 0.05 (LOO
  // MAE 0.083 m vs 0.133 m for the mean of the other species); on the five held-out species it
  // beats the nearest species but not the mean species on average (numbers and why in
  // tests/models/cgae_test.cpp). Also tried, by the same LOO: a blend with the same-plan mean,
  // kNN, a pseudo-count toward the mean, separate widths for size and proportions, and choosing by
  // relative error; all pick tau 16-24 and none changes the held-out picture.
  //
  // kernel_alpha: weights of the gloss body cues (Cgae::setConditionAnchors); < 0 = chosen by the
  // same leave-one-species-out grid, >= 0 = every cue's weight (0 = off). With the size cue alone
  // the shipped table's choice was tau 20, shrink 0.05, alpha 0.3 (LOO MAE 0.072 m against 0.083
  // m without it); with the neck, legs and tail cues see docs/RESULTS.md and
  // tests/models/cgae_test.cpp.
  double kernel_tau = 0;
  double kernel_shrink = -1;
  double kernel_alpha = -1;
  uint64_t seed = 1;
  // Species left out of training (ids); default: the five unseen species of the zoo split.
  std::vector<std::string> held_out;
  bool use_default_held_out = true;
};

struct CgaeTrainingHistory {
  double kernel_tau = 0;     // the kernel width used (chosen or given)
  double kernel_shrink = 0;  // the shrinkage used (chosen or given)
  BodyCues kernel_alphas{};  // the body-cue weights used (chosen or given)
  // Leave-one-species-out over the training species of the kernel prior alone (z = 0 before
  // any training): MAE (m) of the chosen kernel and of the mean of the other species.
  double loo_mae_m = 0, loo_mean_species_mae_m = 0;
  std::vector<double> loss;          // VAE loss per step: recon + tail_weight * BCE + beta * KL
  std::vector<double> typical;       // typical-member term per step (added to the optimised loss)
  std::vector<double> recon;         // reconstruction term per step
  std::vector<double> kl;            // KL term per step (before beta)
  std::vector<std::string> species;  // ids trained on
  double seconds = 0;                // wall time of the training loop
};

// The species kernel chosen by leave-one-species-out: each training species' reference bones are
// predicted from the other anchors exactly as the decoder's prior does (phi-weighted normalised
// log-lengths, mirror-averaged, hard tail gate at share 0.5, shifted by the body cues), and the
// (tau, shrink, alphas) of the grid with the smallest mean absolute error in metres wins (the
// first on ties; the neck, legs and tail weights are chosen one at a time for each size weight,
// as they are about disjoint bones). tau_given > 0 / shrink_given >= 0 fix that coordinate,
// alpha_given >= 0 every cue's weight. anchors (K, 256), anchor_bones (K, 24) metres,
// anchor_cues (K, 4) (undefined: the alphas are 0), K >= 2; log_mean / log_std as
// Cgae::setBoneStatistics.
struct CgaeKernelChoice {
  double tau = 0, shrink = 0;
  BodyCues alphas{};
  double loo_mae_m = 0;               // of the chosen kernel
  double loo_mean_species_mae_m = 0;  // predicting each species by the mean of the others
};
CgaeKernelChoice chooseSpeciesKernel(const torch::Tensor& anchors,
                                     const torch::Tensor& anchor_bones,
                                     const torch::Tensor& log_mean, const torch::Tensor& log_std,
                                     double tau_given = 0, double shrink_given = -1,
                                     const torch::Tensor& anchor_cues = {},
                                     double alpha_given = -1);

// One individual of `species`: reference bones scaled as described above; tail bones of a
// tailless species stay 0. All lengths > 0 otherwise (factors are clamped to >= 0.5).
BoneLengths sampleIndividual(const Species& species, Rng& rng, double scale_sd, double bone_sd);

// The training species of trainCgae, prepared once: sets the model's bone statistics (from 8
// individuals per species drawn with `rng`) and its condition anchors. trainCgae and the
// training pipeline (models/stage_training.h) share it and cgaeStepLoss.
struct CgaeTrainingSet {
  std::vector<const Species*> species;  // rows of the table, not owned
  std::vector<std::string> ids;
  torch::Tensor conditions;  // (K, 256) WordNet vectors of `species`
  torch::Tensor body_cues;   // (K, 4) their gloss body cues
  CgaeKernelChoice kernel;   // the kernel used (chosen or given)
};
CgaeTrainingSet prepareCgaeTraining(Cgae& model, const SpeciesTable& table,
                                    const CgaeTrainingOptions& options, Rng& rng);

struct CgaeStepLosses {
  torch::Tensor optimised;  // loss + typical_weight * typical, not yet backwarded
  double loss = 0, typical = 0, recon = 0, kl = 0;
};
// One batch of options.batch individuals drawn with `rng`, reparameterised with `noise`, the
// model in training mode.
CgaeStepLosses cgaeStepLoss(Cgae& model, const CgaeTrainingSet& set,
                            const CgaeTrainingOptions& options, Rng& rng, at::Generator& noise);

// Trains `model` in place on the table minus the held-out species: sets its bone statistics from
// the training individuals, then `steps` AdamW steps. Uses options.beta (pass config.beta to
// follow the config). Throws std::invalid_argument when a held-out id is not in the table or no
// species is left to train on.
CgaeTrainingHistory trainCgae(Cgae& model, const SpeciesTable& table,
                              const CgaeTrainingOptions& options);

// Errors of the typical member (z = 0) against a species' reference bones, and of the baselines a
// prior must beat. Mean absolute error over the 24 bones, metres; rel = mean |b̂ - b| / b over the
// bones that exist.
struct CgaeSpeciesError {
  std::string id;
  double cgae_mae_m = 0, cgae_rel = 0;
  double mean_species_mae_m = 0, mean_species_rel = 0;  // mean bones of the training species
  double same_plan_mae_m = 0, same_plan_rel = 0;        // mean of the training species of its plan
  double nearest_mae_m = 0, nearest_rel = 0;            // training species nearest in c (cosine)
  std::string nearest_id;
};

// For every id of `evaluated`, compared against baselines built from `trained` ids only.
std::vector<CgaeSpeciesError> evaluateCgae(Cgae& model, const SpeciesTable& table,
                                           const std::vector<std::string>& trained,
                                           const std::vector<std::string>& evaluated);

}  // namespace xmogen
