// The test items of an evaluation (DESIGN §5): the clips of a split, each with one of its captions
// and the frames that caption covers, cut to a length the model can generate.
//
// Protocol (T2M / MARDM): every repeat draws a new caption per clip and a new crop of clips longer
// than the model's window, so the spread over repeats covers the test set's caption choice as
// well as the generator's noise. `--max-texts N` evaluates a fixed subset of N clips, drawn once
// from the seed, so that every row of a table and every repeat sees the same clips.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/motion_clip.h"
#include "core/skeleton.h"

namespace xmogen {

struct EvalItem {
  std::string clip_id;
  std::string species;  // the dataset's species id
  BodyPlan plan = BodyPlan::kBiped;
  BoneLengths reference{};  // the species' reference bone lengths (species.json)
  std::string caption;
  MotionClip real;  // the ground truth, `frames` frames
  int frames = 0;   // what the generator is asked for: a multiple of 4 in the range
};

struct EvalItemOptions {
  std::string split = "test";
  int max_texts = 0;  // 0: every clip of the split
  // The model's trainable range: crops are cut to at most max_frames, rounded down to a
  // multiple of 4; a caption covering fewer than min_frames frames is not used.
  int min_frames = 4, max_frames = 196;
  uint64_t seed = 0;
};

// The clips evaluated: the split's ids, or a subset of max_texts drawn with the seed (in split
// order). Throws std::runtime_error naming the dataset and split when it has no clips.
std::vector<std::string> evalClipIds(const Dataset& data, const EvalItemOptions& options);

// The items of repeat `repeat` (0-based) for those clips: per clip one caption drawn with
// (seed, repeat), its time range (0#0 = the whole clip), a crop of at most max_frames at a random
// start. A clip whose captions all cover fewer than min_frames frames gives no item (`skipped`
// counts them). Same seed and repeat, same items.
std::vector<EvalItem> evalItems(const Dataset& data, const std::vector<std::string>& clip_ids,
                                int repeat, const EvalItemOptions& options, int* skipped = nullptr);

}  // namespace xmogen
