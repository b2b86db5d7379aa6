// `xmogen eval`'s tables (issue 5, DESIGN §5): generated motions judged by the separately trained
// evaluator (models/evaluator.h) with the field's metrics (models/eval_metrics.h,
// core/motion_metrics.h), each figure a mean over repeats with its 95% half-width.
//
//  - evaluateGeneration: a Real row (ground-truth clips against their captions) and one row per
//    model; every model generates, for every test item, the item's caption for its species and
//    length, with seeds that depend on (seed, repeat, item) only, so rows see the same texts.
//  - evaluateCompressors: the paper's Table 3, reconstructions of the ground truth through each
//    motion AE (none / VQ / FSQ / RVQ bottleneck): Top-1, FID, MM-Dist and MME of the decoded
//    positions BEFORE bone lengths are enforced (the AE's own rigidity is what MME measures
//    there; generation enforces the species' bones, so its MME measures the skeleton chosen).
//    A codec marked as_generated is decoded the way generation decodes instead, so its row is
//    directly comparable with evaluateGeneration's.
//
// FID is measured against a reference pass over the same clips with its own caption choice and
// crops (repeat index kReferenceRepeat), the same for every row; so the Real row's FID is the
// floor set by cropping and caption choice alone.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/eval_items.h"
#include "core/eval_table.h"
#include "models/evaluator.h"
#include "models/motion_codec.h"
#include "models/xmogen_model.h"

namespace xmogen {

constexpr int kReferenceRepeat = 1 << 20;

struct EvalRunOptions {
  EvalItemOptions items;  // split, max_texts, seed; frame limits are set from the models
  int repeats = 10;
  int rprecision_batch = 32;
  int diversity_pairs = 300;
  // MultiModality: multimodality_generations motions for each of the first multimodality_texts
  // items, multimodality_pairs pairs each (the paper: 96, 30, 10). 0 texts = not measured.
  int multimodality_texts = 0;
  int multimodality_generations = 30;
  int multimodality_pairs = 10;
  int generation_batch = 32;
  GenerationSettings settings;  // iterations, steps, guidance, cleanup for every model
  // evaluateGeneration also adds, after the table's rows, one row per (row, species) with the
  // physical metrics (MME, skating, penetration) over that species' clips only, named
  // "ROW / SPECIES": where a split's skating or MME comes from. The embedding metrics are not
  // split, as R-precision's batches and FID's statistics need the whole set.
  bool by_species = false;
  // Generate on each clip's reference skeleton (the dataset's species.json) instead of the CGAE's
  // prediction for its species: the generator with a perfect prior. On seen species the two
  // differ by the CGAE's few mm; on held-out species this separates the prior's error from the
  // generator's (MME then reads ~0, as the decoded positions are fitted to the bones given).
  bool reference_skeleton = false;
};

// A model row: `model` null means the row is listed with `note` only (a variant not trained).
struct NamedModel {
  std::string name;
  std::shared_ptr<XMoGenModel> model;
  std::string note;
};
struct NamedCodec {
  std::string name;
  std::shared_ptr<MotionCodec> codec;
  std::string note;
  // Decode as generation does (XMoGenModel::generate): the species' reference skeleton enforced,
  // then the foot cleanup of EvalRunOptions::settings. Such a row is the floor the decoder sets
  // for a generation row of the same model: a generator whose latents were exactly the ground
  // truth's would score it.
  bool as_generated = false;
};

// (what, done, total): "repeat 2/10: generating" and the like, for a progress line.
using EvalProgress = std::function<void(const std::string& what, int done, int total)>;

std::vector<EvalColumn> generationColumns(bool multimodality);
std::vector<EvalColumn> compressorColumns();

EvalTable evaluateGeneration(const Dataset& data, const Evaluator& evaluator,
                             const std::vector<NamedModel>& models, const EvalRunOptions& options,
                             const EvalProgress& progress = {});
EvalTable evaluateCompressors(const Dataset& data, const Evaluator& evaluator,
                              const std::vector<NamedCodec>& codecs, const EvalRunOptions& options,
                              const EvalProgress& progress = {});

}  // namespace xmogen
