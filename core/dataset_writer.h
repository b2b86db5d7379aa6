// Writing a dataset folder (layout in core/dataset.h) so that nothing is ever half-written: the
// dataset is built in a sibling staging folder OUT.partial-PID and renamed to OUT by commit();
// an old dataset at OUT is only removed once the new one is in place. A writer destroyed
// without commit() (an exception, a failed import) removes its staging folder; a killed process
// leaves OUT.partial-PID behind, which the next writer for OUT removes once that PID is gone.
//
// Used by the procedural zoo (core/zoo_dataset.cpp), the importers (core/dataset_import.h) and
// `data merge` (core/dataset_merge.h).
#pragma once

#include <array>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/feature_stats.h"
#include "core/motion_clip.h"
#include "core/species_table.h"

namespace xmogen {

enum SplitIndex : int { kTrainSplit = 0, kValSplit = 1, kTestSplit = 2, kTestUnseenSplit = 3 };

// Deterministic 80/10/10 train/val/test split of an id (FNV-1a hash of the id's bytes), for
// sources that bring no split files. Stable across runs, machines and clip order.
SplitIndex hashSplit(const std::string& id);

// Throws std::runtime_error when `out` is `input`, lies inside it or contains it (compared as
// weakly_canonical paths, so "src/.", a symlink or a relative spelling are caught too): commit()
// replaces `out` as a whole, which would delete the input (the user's .bvh files, a dataset
// being merged). `role` names the input in the message ("source", "input dataset"). Callers run
// it before the writer exists, so nothing is written or deleted when it throws.
void refuseOutputOverlapping(const std::filesystem::path& input, const std::filesystem::path& out,
                             const std::string& role);

class DatasetWriter {
 public:
  // Throws std::runtime_error when `out` exists and !force, or the staging folder cannot be made.
  DatasetWriter(const std::filesystem::path& out, bool force);
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  const std::filesystem::path& out() const { return out_; }
  const std::filesystem::path& stagingDir() const { return tmp_; }

  // Low-level writes into the staging folder. Safe to call from several threads for distinct
  // ids (the zoo writes clips in parallel).
  void writeJoints(const std::string& id, const MotionClip& clip) const;
  void writeCaptions(const std::string& id, const std::vector<Caption>& captions) const;

  // High-level: joints, captions, a meta.jsonl line (`meta_json` is one JSON object; the clip's
  // fields are "id","species","source","frames","fps" plus any extras the caller put in it) and
  // the split; train clips add to the feature statistics. Not thread-safe; lines keep call order.
  // Throws std::invalid_argument for an id added before (its joints would be overwritten and the
  // dataset would list it twice), for a clip of fewer than 2 frames (no motion to learn) and for
  // a clip with a non-finite position (naming the id, the frame and the joint) or feature.
  void addClip(const std::string& id, const MotionClip& clip, const std::vector<Caption>& captions,
               const std::string& meta_json, SplitIndex split);
  // `base`, or base_2, base_3, ...: the first id no clip has yet.
  std::string unusedId(const std::string& base) const;

  int clipCount() const { return static_cast<int>(meta_lines_.size()); }
  int splitSize(SplitIndex s) const { return static_cast<int>(splits_[s].size()); }
  const FeatureMoments& trainMoments() const { return train_; }

  // Writes meta.jsonl, splits/, species.json and stats/, then renames the staging folder to
  // out(). Used by the zoo, which collects its lines itself; `splits` are ids in file order.
  void commit(const std::vector<std::string>& meta_lines,
              const std::array<std::vector<std::string>, 4>& splits, const SpeciesTable& species,
              const FeatureStats& stats);
  // Commits what addClip() collected, with statistics of the train split. Throws when no clip
  // was added. When the train split has fewer than two feature rows the statistics come from
  // every clip instead, and `*stats_from_all` (if given) is set.
  void commit(const SpeciesTable& species, bool* stats_from_all = nullptr);

 private:
  std::filesystem::path out_, tmp_;
  bool committed_ = false;
  std::vector<std::string> meta_lines_;
  std::array<std::vector<std::string>, 4> splits_;
  std::set<std::string> ids_;  // of the clips addClip() took
  FeatureMoments train_, all_;
};

}  // namespace xmogen
