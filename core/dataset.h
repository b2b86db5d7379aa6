// A dataset folder (DESIGN §3), readable with numpy:
//   joints/ID.npy        float32 (T, 25, 3) positions
//   texts/ID.txt         one caption a line: caption#start_sec#end_sec (0#0 = whole clip)
//   meta.jsonl           {"id","species","source","frames","fps":20, ...}
//   species.json         the species used, with bone lengths
//   splits/train.txt val.txt test.txt test_unseen.txt
//   stats/mean.npy std.npy   (76,) feature statistics of the train split
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/feature_stats.h"
#include "core/motion_clip.h"
#include "core/species_table.h"

namespace xmogen {

struct ClipMeta {
  std::string id;
  std::string species;
  std::string source;  // "zoo", "humanml3d", "bvh", ...
  int frames = 0;
  int fps = kFps;
  std::vector<std::string> actions;  // zoo clips: action names in play order
};

struct Caption {
  std::string text;
  double start_s = 0, end_s = 0;  // 0, 0 = the whole clip
};

extern const char* const kSplitNames[4];  // train, val, test, test_unseen

class Dataset {
 public:
  // Reads meta.jsonl, species.json and the split files; clips and texts are read on demand.
  // Throws std::runtime_error naming the file and line of anything malformed.
  static Dataset open(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  const std::vector<ClipMeta>& clips() const { return clips_; }
  const SpeciesTable& species() const { return species_; }
  // Ids of a split ("train", "val", "test", "test_unseen"); empty when the file is absent.
  const std::vector<std::string>& split(const std::string& name) const;

  MotionClip readClip(const std::string& id) const;
  std::vector<Caption> readCaptions(const std::string& id) const;
  FeatureStats readStats() const;
  // A sha256 of what training takes from the dataset: the train split's clip ids, its feature
  // statistics and the clips' metadata (a resumed run must be on the data it started on).
  std::string fingerprint() const;

 private:
  std::filesystem::path dir_;
  std::vector<ClipMeta> clips_;
  SpeciesTable species_;
  std::map<std::string, std::vector<std::string>> splits_;
};

// Parses "caption#start#end"; lines without '#' are whole-clip captions. Throws naming `where`.
Caption parseCaptionLine(const std::string& line, const std::string& where);
std::string formatCaptionLine(const Caption& c);

}  // namespace xmogen
