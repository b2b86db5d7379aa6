// Training of stage 2 (DESIGN §4 "M-Trans", "Flow head", "MCM guidance"): the generator learns
// on latents of the frozen motion AE, conditioned on the frozen text tower's features and the
// species' T-pose, with the frozen MCM as a guidance loss.
//
// The model learns whole motions, as MARDM and MoMask train their masked transformers: each row
// of a batch is one clip's latent sequence (at most config.train.gen_max_frames feature rows, a
// random window of that many when the clip is longer), padded to the batch's longest row with a
// validity mask. So the model sees every position a generation of the clips' lengths uses, and a
// caption always describes the motion it is paired with (a crop of a multi-action clip would
// not do what its caption says).
//
// One step (generatorLoss), for a batch of normalised latents Z (B, L, d) with row lengths L_b:
//  - masking: per row u ~ U(0, 1), gamma = cos(pi/2 u), max(1, ceil(gamma L_b)) positions chosen
//    at random among the row's valid ones are masked; of those, 10% get a N(0, I) noise latent, 88%
//    the [M] token, 2% keep their latent (MaskGIT/MARDM's corruption, so the model also fixes wrong
//    visible tokens);
//  - condition dropout: a row gets the null text with probability config.mtrans.cond_drop
//    (and always when it has no caption);
//  - flow loss: for every masked token, config.flow.draws draws of (tau ~ U(0, 1), n ~ N(0, I))
//    reuse its hidden state h (M-Trans runs once, padding not attended); z_tau = (1 - tau) n +
//    tau z; mean squared error of v(z_tau, tau, h) against z - n over all masked tokens, draws
//    and channels (padding is never masked, so never in the loss);
//  - MCM guidance: the first draw's clean estimate z_tau + (1 - tau) v replaces the masked
//    positions, the visible ones are the true latents (detached); denormalised, the frozen MCM
//    reads each row's valid prefix only (its GRU would otherwise carry padding into its final
//    state; the GRU is causal, so its output at a row's last valid token is exactly that, all
//    rows in one pass) and L_guide = the standardised bone-length MSE
//    against the true bones over all rows.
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
// without a caption (always the null condition); valid (B, L) bool, optional (all valid): true
// on each row's first L_b >= 1 positions, false on the padding after them (std::invalid_argument
// for any other pattern). Padded latents are never read: any values there give the same loss.
// `mcm` must be frozen (freezeModule: eval, no requires_grad): std::invalid_argument otherwise.
// The generator's mode (train/eval) is the caller's.
GeneratorLoss generatorLoss(XMoGenGenerator& generator, Mcm& mcm, const torch::Tensor& latents,
                            const torch::Tensor& tpose, const TextFeatures& text,
                            const torch::Tensor& bones, const ModelConfig& config,
                            torch::Generator& rng, const torch::Tensor& no_text = {},
                            const torch::Tensor& valid = {});

// The frozen AE's latents of every clip of `data`, each encoded on its own (the conv AE would
// carry padding into the last tokens of a padded batch): (rows / 4, d) for clip i, rows cut to a
// multiple of 4; an empty tensor for a clip under 4 rows. Un-normalised. Eval mode, no gradient.
// The AE is frozen while the generator trains, so genTrainStep computes these once.
std::vector<torch::Tensor> clipLatents(MotionAe& ae, const MotionData& data);

// A stage-2 batch of whole clips.
struct ClipBatch {
  torch::Tensor latents;      // (B, L, d) normalised; zeros after a row's length
  torch::Tensor valid;        // (B, L) bool: the row's first lengths[b] positions
  torch::Tensor bones;        // (B, 24) metres
  std::vector<int> clips;     // clip index of each row in the MotionData
  std::vector<int> starts;    // first token of the row in its clip (0 unless it was capped)
  std::vector<int> lengths;   // tokens of each row
  std::vector<int> captions;  // caption index per row (-1 when the clip has none)
  int size() const { return static_cast<int>(clips.size()); }
};

// The latent tokens [first, end) a caption describes among a clip's `tokens`: all of them for a
// whole-clip caption (0#0), those of its time span otherwise (at least one).
std::pair<int, int> captionTokens(const Caption& caption, int tokens);

// `batch` rows drawn with `rng`: per row (in one (batch, 3) draw) a clip uniformly among those of
// at least one token, a window start and a caption. The row is the caption's tokens
// (captionTokens); more than max_tokens of them give a random window of max_tokens of the cached
// latents (the tokens of the whole clip, so they keep the context across the window's edges);
// L = the longest row. `latents` is clipLatents'
// output for `data`, normalised by `generator`. Throws std::runtime_error when no clip has a
// token or max_tokens < 1.
ClipBatch sampleClipBatch(const std::vector<torch::Tensor>& latents, const MotionData& data,
                          const XMoGenGenerator& generator, int batch, int max_tokens,
                          torch::Generator& rng);

// Per-channel mean and standard deviation (d,) each of the frozen AE's latents of every clip of
// `data` (whole clips, rows cut to a multiple of 4; clips under 4 rows skipped), for
// XMoGenGenerator::setLatentStatistics. The spread is floored at 1e-4 (a dead channel would
// otherwise divide by zero). Eval mode, no gradient. The second form takes clipLatents' output.
std::pair<torch::Tensor, torch::Tensor> latentStatistics(MotionAe& ae, const MotionData& data);
std::pair<torch::Tensor, torch::Tensor> latentStatistics(const std::vector<torch::Tensor>& latents);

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
  ModelConfig config;                       // batch and gen_max_frames from config.train
  torch::Generator rng = makeGenerator(0);  // batches and every draw of the loss
  // clipLatents(ae, *data); filled by the first genTrainStep when empty. A pure function of the
  // frozen AE and the data, so a resumed run rebuilds the same cache.
  std::vector<torch::Tensor> latents;
};

// One step for TrainLoop (models/trainer.h): samples config.train.batch whole clips
// (sampleClipBatch, capped at config.train.gen_max_frames / 4 tokens) with ctx.rng, builds the
// T-poses of the rows' species, encodes one caption per row with the tower (rows without a
// caption get the null text), runs generatorLoss with the rows' validity mask in training mode
// and calls backward() on the total. No zero_grad, clipping or optimizer step: the loop does those.
// Returns {"loss": total, "flow": flow, "guide": guide}. Use as
//   loop.addModule("gen", ctx.generator.ptr());
//   loop.addGenerator("gen_data", ctx.rng);  // so --resume continues the same draws
//   loop.run([&](int) { return genTrainStep(ctx); });
std::map<std::string, double> genTrainStep(GenTrainContext& ctx);

// Plain loop for tests and quick experiments (like trainMotionAe): caches the clips' latents
// and sets the generator's latent statistics from them (latentStatistics), freezes `ae` and `mcm`,
// then `steps` steps of genTrainStep with ctx.rng = makeGenerator(seed), AdamW (makeAdamW), the
// warm-up + cosine learning rate of ae_training.h and clipping at config.train.grad_clip. Returns
// the total loss of every step; the generator is left in eval mode.
TrainHistory trainGenerator(XMoGenGenerator& generator, MotionAe& ae, Mcm& mcm,
                            const TextTower& text, const MotionData& data,
                            const std::vector<BodyPlan>& plans, const ModelConfig& config,
                            int steps, uint64_t seed);

}  // namespace xmogen
