// Importers from public motion datasets and BVH files into our dataset layout (core/dataset.h),
// all in DESIGN §2 conventions (25 joints, metres, y-up, facing +Z at frame 0, 20 fps).
//
// Formats:
//  - HumanML3D: SRC/new_joints/ID.npy float32 (T, 22, 3), 20 fps, metres, y-up, facing +Z, floor
//    at 0 (already our conventions: joints are stored as they are, the tail on the pelvis);
//    SRC/texts/ID.txt lines `caption#tokens#start#end` (tokens dropped; start/end in seconds,
//    0#0 = whole clip, others caption a sub-segment and keep their times);
//    SRC/train.txt val.txt test.txt ids one a line.
//  - KIT-ML (HumanML3D's KIT preprocessing): the same layout, (T, 21, 3) in millimetres at
//    12.5 fps; mapped onto our 25 joints (kitToSkeleton) and normalised like BVH clips.
//  - AniMo4D: SRC/new_joints (or joints) ID.npy (T, 30, 3), texts lines
//    `species#gender#caption#tokens#start#end`, split files as above; mapped onto the quadruped
//    skeleton (animoToSkeleton); species resolved against the species table or measured.
//  - BVH: a .bvh file or a folder of them, one clip each (core/bvh_import.h); captions from a
//    CMU index CSV (subject, trial, description) or a two-column `file,caption` CSV/TSV.
//
// Splits: the source's split files when present (ids listed in none of them, and every id of a
// source without split files, get hashSplit(id)); statistics of the train split.
// A clip that cannot be imported is reported with the reason and skipped.
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/motion_clip.h"
#include "core/species_table.h"

namespace xmogen {

// Range of a source frame rate given by the user (capture runs at 1 fps or more; resampling a
// clip from 0.001 fps to 20 made it 20,000 times longer, and 1e-300 fps overflowed the frame
// count).
constexpr double kMinSourceFps = 1;
constexpr double kMaxSourceFps = 1000;

struct DatasetImportOptions {
  std::filesystem::path out;
  bool force = false;   // replace an existing dataset at `out`
  bool strict = false;  // fail on the first clip that cannot be imported
  // Species for every clip (id, display name or WordNet lemma); empty = the format's default
  // (humans: human_adult_man; AniMo4D: each text file's species field).
  std::string species;
  std::filesystem::path captions;  // BVH only: CMU index or `file,caption` CSV/TSV
  std::filesystem::path mapping;   // BVH only: joint-name mapping JSON (core/bvh_mapping.h)
  // Source units: "auto" (format default: HumanML3D m, KIT mm, AniMo4D m or cm by size, BVH by
  // leg length) or m, cm, mm, in, cmu.
  std::string units = "auto";
  // AniMo4D only: source frame rate, kMinSourceFps to kMaxSourceFps; 0 = AniMo4D's 30.
  double source_fps = 0;
  std::function<void(int done, int total)> progress;
};

struct DatasetImportSummary {
  int imported = 0;
  std::vector<std::string> skipped;   // "FILE: reason" for every clip left out
  std::vector<std::string> warnings;  // things the user should know (uncaptioned clips, ...)
  int split_sizes[4] = {0, 0, 0, 0};
  int frames = 0;
  std::vector<std::string> species;  // ids written to species.json
};

// Throws std::runtime_error when no clip could be imported (listing the first reasons), when
// options.strict and any clip failed, or for an unusable SRC / output.
DatasetImportSummary importHumanMl3dDataset(const std::filesystem::path& src,
                                            const DatasetImportOptions& options);
DatasetImportSummary importKitDataset(const std::filesystem::path& src,
                                      const DatasetImportOptions& options);
DatasetImportSummary importAnimoDataset(const std::filesystem::path& src,
                                        const DatasetImportOptions& options);
DatasetImportSummary importBvhDataset(const std::filesystem::path& src,
                                      const DatasetImportOptions& options);

// ---- pieces, exposed for tests ----

// One HumanML3D/KIT text line `caption#tokens#start#end`; `where` is "FILE:LINE" for errors.
Caption parseHumanMl3dTextLine(const std::string& line, const std::string& where);

struct AnimoTextLine {
  std::string species, gender;
  Caption caption;
};
// One AniMo4D text line `species#gender#caption#tokens#start#end`.
AnimoTextLine parseAnimoTextLine(const std::string& line, const std::string& where);

// Split files SRC/{train,val,test}.txt -> id -> split (empty when none exist).
std::map<std::string, int> readSourceSplits(const std::filesystem::path& src);

// KIT-ML joint order (HumanML3D's KIT preprocessing): 0 root, 1 BP, 2 BT, 3 BLN (neck base,
// arms attach), 4 BUN (head), 5-7 left shoulder/elbow/wrist, 8-10 right, 11-15 left hip, knee,
// ankle, mid-foot, toe, 16-20 right. Ours: spine1 = BP, spine2 halfway BP-BT, spine3 = BT,
// neck = BLN, head = BUN, collars halfway between BLN and the shoulder, foot = toe (the
// mid-foot has no joint of ours), tail on the pelvis. Units are kept (no scaling here).
constexpr int kKitJoints = 21;
std::array<Vec3, kNumJoints> kitToSkeleton(const Vec3* kit21);

// One KIT-ML npy (T, 21, 3) -> our clip: mapped, scaled by metres_per_unit, normalised
// (normalizeClip) from `source_fps` to 20 fps. Throws naming the file for a wrong shape.
MotionClip importKitClip(const std::filesystem::path& npy, double metres_per_unit = 0.001,
                         double source_fps = 12.5);

// AniMo4D 30-joint order (AniMo's data_generation/json2npy/utils/config.yaml).
constexpr int kAnimoJoints = 30;
// Maps one frame onto the quadruped skeleton; units kept. Where AniMo has no joint of ours:
// spine1/spine2 at 1/3 and 2/3 of root->chest, tail3 continues tail1->tail2 by the same length,
// and the hind foot (ground contact below the hock; AniMo's rearFoot is the hock) is left on
// the hock here: animoClipToSkeleton places it.
std::array<Vec3, kNumJoints> animoToSkeleton(const Vec3* animo30);
// Whole clip (frames x 30, any units, y-up) -> frames x 25: the hind foot goes straight below
// the hock by the height the hocks keep above the fore feet's floor in stance (the lowest hock
// over the standing frames, measured from the lowest fore foot there), at least 2% of the leg.
std::vector<std::vector<Vec3>> animoClipToSkeleton(const std::vector<std::vector<Vec3>>& animo);

// One AniMo4D npy (T, 30, 3) -> our quadruped clip, normalised from `source_fps`. Units:
// metres_per_unit when given, else m or cm, whichever brings the hind leg closer to
// `expected_leg_m` (hip to hock; 0 = 0.4 m). Throws naming the file for a wrong shape.
MotionClip importAnimoClip(const std::filesystem::path& npy, std::optional<double> metres_per_unit,
                           double source_fps = 30, double expected_leg_m = 0);

// Species by id, display name or WordNet lemma (case-insensitive; spaces, '-' and '_' alike);
// nullptr when none matches.
const Species* resolveSpecies(const SpeciesTable& table, const std::string& name);
// Species id for a name: lower-case, spaces and '-' as '_', other characters dropped
// ("Snow Leopard" -> "snow_leopard"). Throws when nothing is left.
std::string speciesIdFromName(const std::string& name);
// A species entry for a name the table lacks: id from the name ([a-z0-9_]), quadruped, family
// "unknown", bones given (measured), gait speeds from the hip height by Froude numbers.
Species measuredSpecies(const std::string& name, const BoneLengths& bones);

// BVH captions: file stem -> caption. A CMU index (header with "Subject", "Trial" and a
// description column) keys by "SUBJECT_TRIAL" with numbers without leading zeros; a two-column
// file (comma or tab) keys by the file stem of its first column.
class CaptionIndex {
 public:
  static CaptionIndex load(const std::filesystem::path& path);
  // Caption for a BVH file, or nullptr. CMU names 01_01.bvh, 001_01.bvh and 131_02.bvh match
  // subject 1 trial 1, subject 1 trial 1 and subject 131 trial 2.
  const std::string* find(const std::filesystem::path& bvh_file) const;
  size_t size() const { return by_key_.size(); }

 private:
  std::map<std::string, std::string> by_key_;
  bool cmu_ = false;
};

}  // namespace xmogen
