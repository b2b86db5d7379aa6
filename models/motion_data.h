// Motion clips of one dataset split as normalised feature tensors (DESIGN §2, §3), and the random
// crops the motion autoencoder, the MCM and the generator train on.
//
// Every clip is encoded once (encodeFeatures, then FeatureStats::normalize with the statistics
// of the train split) and kept in memory as a (rows, 76) float32 tensor; row t describes frame
// t+1 of the clip. Crops are drawn with a torch::Generator, so a batch sequence is a pure
// function of the seed and the data.
//
// Validity rules (MotionData::load refuses anything else):
//  1. the split exists and holds at least one clip;
//  2. every clip's species is in the dataset's species.json (Dataset::open checks this).
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/feature_stats.h"

namespace xmogen {

// One clip of a split.
// Largest difference (metres) of any bone between a clip and its species' reference bones for
// which the reference is used as the clip's skeleton.
constexpr double kOwnBonesTolerance = 1e-3;

struct MotionItem {
  std::string id;
  std::string species;     // species id
  int species_index = 0;   // index into MotionData::speciesIds()
  torch::Tensor features;  // (rows, 76) float32, normalised; rows = frames - 1
  // (24,) float32, metres: the skeleton the clip moves on. The species' reference bones when the
  // clip's own agree with them within kOwnBonesTolerance (the zoo's clips are made on them), else
  // the clip's own, measured (mean over frames): an imported subject or animal is not the
  // table's typical member, and the T-pose token and the MCM target must be the body the latents
  // encode.
  torch::Tensor bones;
  std::vector<Caption> captions;
  int rows() const { return static_cast<int>(features.size(0)); }
};

// A training batch: B crops of the same length.
struct Batch {
  torch::Tensor features;     // (B, T, 76) float32, normalised
  torch::Tensor bones;        // (B, 24) float32, metres
  torch::Tensor species;      // (B,) int64, index into MotionData::speciesIds()
  std::vector<int> clips;     // index of each crop's clip in the MotionData
  std::vector<int> starts;    // first feature row of each crop
  std::vector<int> captions;  // one caption index per crop (-1 when the clip has none)
  int size() const { return static_cast<int>(clips.size()); }
};

class MotionData {
 public:
  // Loads every clip of `split` ("train", "val", "test", "test_unseen"), normalised with
  // `stats` (pass dataset.readStats(): always the train statistics, also for held-out splits).
  // Throws std::runtime_error naming the dataset and the split when the split is empty.
  static MotionData load(const Dataset& dataset, const std::string& split,
                         const FeatureStats& stats);

  size_t size() const { return items_.size(); }
  const MotionItem& item(size_t i) const { return items_.at(i); }
  const FeatureStats& stats() const { return stats_; }
  // Species ids in the order of MotionItem::species_index (sorted, only those in the split).
  const std::vector<std::string>& speciesIds() const { return species_ids_; }
  // Number of clips with at least `rows` feature rows.
  int clipsWithRows(int rows) const;

  // `batch` random crops of `window_rows` rows (a multiple of 4: the AE has two stride-2
  // stages). Clips are drawn uniformly among those at least window_rows long (shorter clips are
  // never padded: repeating a frame would teach the model that motion stops); start rows and
  // caption indices are drawn uniformly too. Throws when window_rows is not a positive multiple
  // of 4 or no clip is long enough.
  Batch sampleBatch(int batch, int window_rows, torch::Generator& generator) const;
  // Clip i as a batch of one, its rows cut to the largest multiple of 4 (from row 0).
  Batch wholeClip(size_t i) const;
  // The first `window_rows` rows of each listed clip (evaluation over held-out clips). Throws
  // naming the clip when one is shorter.
  Batch leadingCrops(const std::vector<int>& clips, int window_rows) const;

 private:
  std::vector<MotionItem> items_;
  std::vector<std::string> species_ids_;
  FeatureStats stats_;
  std::string where_;  // "dataset DIR split NAME" for messages
};

// A torch::Generator on the CPU seeded with `seed` (what sampleBatch expects).
torch::Generator makeGenerator(uint64_t seed);

}  // namespace xmogen
