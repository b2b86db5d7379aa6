// Training of stage 2 (DESIGN §4 "M-Trans", "Flow head", "MCM guidance"): the generator learns
// on latents of the frozen motion AE, conditioned on the frozen text tower's features and the
// species' T-pose, with the frozen MCM as a guidance loss.
//
// One step (generatorLoss), for a batch of normalised latents Z (B, L, d):
//  - masking: per row u ~ U(0, 1), gamma = cos(pi/2 u), max(1, ceil(gamma L)) positions chosen
//    at random are masked; of those, 10% get a N(0, I) noise latent, 88% the [M] token, 2% keep
//    their latent (MaskGIT/MARDM's corruption, so the model also fixes wrong visible tokens);
//  - condition dropout: a row gets the null text with probability config.mtrans.cond_drop
//    (and always when it has no caption);
//  - flow loss: for every masked token, config.flow.draws draws of (tau ~ U(0, 1), n ~ N(0, I))
//    reuse its hidden state h (M-Trans runs once); z_tau = (1 - tau) n + tau z; mean squared error
//    of v(z_tau, tau, h) against z - n over all masked tokens, draws and channels;
//  - MCM guidance: the first draw's clean estimate z_tau + (1 - tau) v replaces the masked
//    positions, the visible ones are the true latents (detached); denormalised, the frozen MCM
//    reads the sequence and L_guide = its standardised bone-length MSE against the true bones.
//    The MCM's weights get no gradient, but Zhat does, so the guidance trains the generator.
//  - total = flow + config.flow.guide_weight * guide.
// Every random draw comes from the torch::Generator argument, in a fixed order, so a seed fixes
// the step (dropout, when config.mtrans.dropout > 0, uses torch's default generator, which
// TrainLoop checkpoints too).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/species_table.h"
#include "models/ae_training.h"
#include "models/generator.h"
#include "models/mcm.h"
#include "models/model_config.h"
#include "models/motion_ae.h"
#include "models/motion_data.h"
#include "models/text_encoder.h"

namespace xmogen {

struct GeneratorLoss {
  torch::Tensor total, flow, guide;  // scalars; guide is 0 (no graph) when guide_weight is 0
};

// latents (B, L, d) normalised (generator->normalizeLatents of the frozen AE's encode); tpose
// (B, 25, 3) metres; text: B rows; bones (B, 24) metres; no_text (B,) bool, optional: rows
// without a caption (always the null condition). `mcm` must be frozen (freezeModule: eval, no
// requires_grad): std::invalid_argument otherwise. The generator's mode (train/eval) is the
// caller's.
GeneratorLoss generatorLoss(XMoGenGenerator& generator, Mcm& mcm, const torch::Tensor& latents,
                            const torch::Tensor& tpose, const TextFeatures& text,
                            const torch::Tensor& bones, const ModelConfig& config,
                            torch::Generator& rng, const torch::Tensor& no_text = {});

// Per-channel mean and standard deviation (d,) each of the frozen AE's latents of every clip of
// `data` (whole clips, rows cut to a multiple of 4; clips under 4 rows skipped), for
// XMoGenGenerator::setLatentStatistics. The spread is floored at 1e-4 (a dead channel would
// otherwise divide by zero). Eval mode, no gradient.
std::pair<torch::Tensor, torch::Tensor> latentStatistics(MotionAe& ae, const MotionData& data);

// Body plan of every species of `data`, indexed like MotionItem::species_index (for
// tposeTensor). Throws std::runtime_error naming a species missing from `species`.
std::vector<BodyPlan> speciesPlans(const MotionData& data, const SpeciesTable& species);

// Everything one generator training step reads. The generator is trained; the AE, the MCM and
// the text tower are frozen (genTrainStep freezes the AE and the MCM each step; the tower's
// encode() runs without gradient). Not owned: text, data.
struct GenTrainContext {
  XMoGenGenerator generator{nullptr};  // latent statistics already set (latentStatistics)
  MotionAe ae{nullptr};
  Mcm mcm{nullptr};
  const TextTower* text = nullptr;
  const MotionData* data = nullptr;         // the train split
  std::vector<BodyPlan> plans;              // speciesPlans(*data, ...)
  ModelConfig config;                       // batch and crop from config.train
  torch::Generator rng = makeGenerator(0);  // batches and every draw of the loss
};

// One step for TrainLoop (models/trainer.h): samples config.train.batch crops of
// config.train.window_frames rows from ctx.data with ctx.rng, encodes them with the frozen AE,
// normalises, builds the T-poses of the rows' species, encodes one caption per row with the
// tower (rows without a caption get the null text), runs generatorLoss in training mode and
// calls backward() on the total. No zero_grad, clipping or optimizer step: the loop does those.
// Returns {"loss": total, "flow": flow, "guide": guide}. Use as
//   loop.addModule("gen", ctx.generator.ptr());
//   loop.addGenerator("gen_data", ctx.rng);  // so --resume continues the same draws
//   loop.run([&](int) { return genTrainStep(ctx); });
std::map<std::string, double> genTrainStep(GenTrainContext& ctx);

// Plain loop for tests and quick experiments (like trainMotionAe): sets the generator's latent
// statistics from `data` (latentStatistics), freezes `ae` and `mcm`, then `steps` steps of
// genTrainStep with ctx.rng = makeGenerator(seed), AdamW (makeAdamW), the warm-up + cosine
// learning rate of ae_training.h and clipping at config.train.grad_clip. Returns the total loss
// of every step; the generator is left in eval mode.
TrainHistory trainGenerator(XMoGenGenerator& generator, MotionAe& ae, Mcm& mcm,
                            const TextTower& text, const MotionData& data,
                            const std::vector<BodyPlan>& plans, const ModelConfig& config,
                            int steps, uint64_t seed);

}  // namespace xmogen
