// `xmogen train STAGE|all --variant NAME --from BUNDLE` (issue 5's ablation table): a variant is
// trained by the same pipeline, but the stages it does not change are copied from an already
// trained bundle instead of being trained again. No LibTorch types here (the CLI includes it).
//
// The rule, from which config fields differ between the --from bundle's config and the variant's
// (differingConfigFields, config_variants.h):
//  1. A field feeds the stages whose weights depend on it: text.* -> textenc; cgae.* -> cgae;
//     ae.* -> ae; mcm.* -> mcm; mtrans.*, flow.* -> gen; train.STAGE_steps -> STAGE;
//     train.window_frames -> ae, mcm (their crops); train.gen_max_frames, train.ema_decay -> gen;
//     train.log_every, train.checkpoint_every and sample.* -> none (bookkeeping and inference
//     settings); every other train.* field (batch, lr, warm-up, decay, clipping) -> all stages.
//  2. A stage is stale when a field feeds it, when --from lacks its part, or when a stage it
//     consumes is stale (mcm reads the AE's latents; gen reads textenc, ae and mcm).
//  3. A stage that is not stale is copied: its parts (textenc with the vocabulary, gen with the
//     length estimator and its range) byte for byte, so they keep their sha256, and its record in
//     the manifest's "stages" gains "copied_from" {bundle, config, sha256 of each part}.
//  4. A stale stage is trained again, except mcm and gen under a quantised AE (ae.bottleneck
//     other than none, the ae_* variants of the compressor table): those are dropped, neither
//     copied (they belong to another AE) nor trained (the table measures the AE alone; the
//     method's stage 2 runs on the continuous AE). `xmogen train mcm|gen --variant ...` can
//     still train them by hand.
// So no_words, no_cgae and no_mcm train gen only; no_morph and mardm_like train ae, mcm and gen;
// ae_vq, ae_fsq and ae_rvq train ae only.
#pragma once

#include <string>
#include <vector>

#include "models/stage_training.h"

namespace xmogen {

struct VariantPlan {
  std::string config_name;             // "BASE+VARIANT"
  std::vector<std::string> changed;    // config fields that differ from the --from bundle's
  std::vector<std::string> copied;     // stages, pipeline order
  std::vector<std::string> retrained;  // stages, pipeline order
  std::vector<std::string> dropped;    // stages, pipeline order
};

// Applies the rule to options.from's config and the variant's. Refuses (std::runtime_error /
// std::invalid_argument, naming the path or field): no variant, an unknown variant, --from that
// is not a bundle, a --from bundle of another config than options.config, a dataset with other
// feature statistics than --from's, an --out that is neither absent nor a bundle of the
// variant's config.
VariantPlan planVariantRun(const StageRunOptions& options);

// Writes options.bundle (created, or updated keeping its parts and records) with the copied
// stages' parts and records from options.from (rule 3); nothing else changes there.
void copyVariantParts(const StageRunOptions& options, const VariantPlan& plan);

// The CLI's entry: plans, checks the requested stages (empty: `all`, which becomes the retrained
// stages; a single stage that the plan copies is refused, it would not be trained), copies, and
// returns the stages to run. `summary` gets one line for the user.
std::vector<std::string> startVariantRun(const StageRunOptions& options,
                                         const std::vector<std::string>& requested,
                                         std::string* summary);

}  // namespace xmogen
