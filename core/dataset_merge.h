// `xmogen data merge`: several dataset folders into one (the paper's UniMo4D is HumanML3D +
// KIT-ML + AniMo4D merged this way), with a species-level held-out split and fresh statistics.
//
// Rules:
//  1. Clip ids become SOURCE_ID, SOURCE being the source folder's name (a second folder of the
//     same name gets SOURCE_2, ...), so ids stay unique; meta lines keep their other fields and
//     gain "source_dataset" and "source_id".
//  2. Species tables are merged: the same id must have the same body plan (else an error); when
//     bone lengths differ the first dataset's entry is kept and a warning is given.
//  3. `unseen` species, chosen deterministically by `seed` among the species that have clips
//     (humans excluded: family "human"), go wholly to test_unseen. Every other clip keeps its
//     source split; a source's test_unseen clips of a species not held out here go to test.
//  4. stats/ are computed afresh from the merged train split.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace xmogen {

struct DatasetMergeOptions {
  std::vector<std::filesystem::path> inputs;
  std::filesystem::path out;
  int unseen = 0;  // species held out as test_unseen
  uint64_t seed = 0;
  bool force = false;
  std::function<void(int done, int total)> progress;
};

struct DatasetMergeSummary {
  int clips = 0;
  int split_sizes[4] = {0, 0, 0, 0};
  std::vector<std::string> unseen;    // species ids held out
  std::vector<std::string> species;   // every species id of the merged table
  std::vector<std::string> warnings;  // bone-length disagreements, ...
};

// Throws std::runtime_error naming the dataset for unreadable inputs, conflicting body plans,
// `unseen` larger than the candidate species, or an existing output without force.
DatasetMergeSummary mergeDatasets(const DatasetMergeOptions& options);

// The held-out species: `k` of `candidates` (sorted ids), chosen by a seeded shuffle.
std::vector<std::string> chooseUnseenSpecies(std::vector<std::string> candidates, int k,
                                             uint64_t seed);

}  // namespace xmogen
