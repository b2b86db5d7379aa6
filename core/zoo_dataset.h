// `xmogen data synth`: writes a procedural-zoo dataset in the layout of core/dataset.h.
// The dataset is built in a temporary sibling folder and renamed into place at the end, so an
// interrupted run never leaves a half-dataset under the target name.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/species_table.h"

namespace xmogen {

struct ZooDatasetOptions {
  std::filesystem::path out;
  int clips = 1000;
  uint64_t seed = 0;
  std::vector<std::string> species;  // ids; empty = every species of the table
  // Held-out species for test_unseen; empty = the default five (kDefaultUnseenSpecies) that are
  // among the chosen species.
  std::vector<std::string> unseen;
  double biped_share = 0.3;  // fraction of clips given to human builds when both plans are used
  int jobs = 0;              // worker threads; 0 = all cores. Output does not depend on it.
  bool force = false;        // replace an existing dataset at `out`
  std::function<void(int done, int total)> progress;  // called from the writer thread
};

// One species from each of five families, held out as in the paper (okapi is the demo's
// "never seen" species).
extern const std::vector<std::string> kDefaultUnseenSpecies;

struct ZooDatasetSummary {
  int clips = 0;
  int frames = 0;
  int split_sizes[4] = {0, 0, 0, 0};  // train, val, test, test_unseen
  std::vector<std::string> unseen;
  double seconds = 0;
};

// Throws std::runtime_error (unknown species, existing output without force, write failures).
ZooDatasetSummary writeZooDataset(const ZooDatasetOptions& options, const SpeciesTable& table);

}  // namespace xmogen
