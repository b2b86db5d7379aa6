// Training of the stage-1 motion parts: the motion AE (with or without a bottleneck) and the
// MCM on the frozen AE's latents. Each stage is a per-step function (one batch, one optimizer
// step, returns the loss) and a plain loop around it; the trainer infrastructure (checkpoints,
// logs, resume) wraps the per-step functions, the loops serve tests and quick experiments.
//
// Optimiser: AdamW with betas (0.9, 0.99) (MARDM's AE setting), lr and weight decay from
// TrainConfig, linear warm-up over warmup_steps then cosine decay to 10% of lr at the last
// step, global-norm gradient clipping at grad_clip. Crops are TrainConfig::window_frames
// feature rows.
//
// Determinism: with torch::manual_seed(s) before building the model and the same `seed` for
// the loop, a run gives the same loss history (the data order comes from a torch::Generator
// seeded with `seed`, the VQ codebook resets from the global generator).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "models/mcm.h"
#include "models/model_config.h"
#include "models/motion_ae.h"
#include "models/motion_data.h"

namespace xmogen {

std::unique_ptr<torch::optim::AdamW> makeAdamW(const std::vector<torch::Tensor>& parameters,
                                               const TrainConfig& train);
// Learning rate of step `step` (0-based) of `total_steps`.
double learningRateAt(const TrainConfig& train, int step, int total_steps);
void setLearningRate(torch::optim::Optimizer& optimizer, double lr);

// One AE step on `batch` (the model is put in training mode): forward, loss, backward, clip,
// optimizer step. Returns the total loss (recon + morph_weight * morph + commitment).
double aeTrainStep(MotionAe& ae, torch::optim::Optimizer& optimizer, const Batch& batch,
                   double grad_clip);
// One MCM step: latents of the frozen AE (eval mode, no gradient) -> MCM loss (standardised
// bone-length MSE). Returns the loss.
double mcmTrainStep(Mcm& mcm, MotionAe& frozen_ae, torch::optim::Optimizer& optimizer,
                    const Batch& batch, double grad_clip);

struct TrainHistory {
  std::vector<double> loss;  // one entry per step
  double seconds_per_step = 0;
};

// `steps` AE steps on `data` (the train split) with batches of train.batch crops.
TrainHistory trainMotionAe(MotionAe& ae, const MotionData& data, const TrainConfig& train,
                           int steps, uint64_t seed);
// An MCM sized for `ae`, with the bone statistics of `data` (the train split).
Mcm makeMcm(const McmConfig& config, const MotionAe& ae, const MotionData& data);
// `steps` MCM steps; the AE is frozen (eval mode, requires_grad off) and stays frozen.
TrainHistory trainMcm(Mcm& mcm, MotionAe& ae, const MotionData& data, const TrainConfig& train,
                      int steps, uint64_t seed);

// Held-out evaluation, all in normalised feature units (eval mode, no gradient).
struct ReconstructionReport {
  double ae_mse = 0;         // MSE of AE reconstructions of every clip (rows cut to 4k)
  double mean_clip_mse = 0;  // MSE of predicting the per-feature mean of `train` for every row
  int clips = 0, rows = 0;
};
ReconstructionReport evaluateReconstruction(MotionAe& ae, const MotionData& held_out,
                                            const MotionData& train);
// MCM bone lengths of every held-out clip (whole clip latents) against the species' bones:
// predicted (N, 24) and target (N, 24), metres.
std::pair<torch::Tensor, torch::Tensor> predictBones(Mcm& mcm, MotionAe& ae,
                                                     const MotionData& held_out);

}  // namespace xmogen
