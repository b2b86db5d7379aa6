#include "core/eval_items.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/clip_edit.h"
#include "core/rng.h"

namespace xmogen {

namespace {

constexpr int kFramesPerToken = 4;

// Frames [first, last] a caption covers in a clip of `frames` frames.
FrameRange captionFrames(const Caption& c, int frames, int fps) {
  if (c.start_s == 0 && c.end_s == 0) return {0, frames - 1};
  const int first = std::clamp(static_cast<int>(std::lround(c.start_s * fps)), 0, frames - 1);
  const int last = std::clamp(static_cast<int>(std::lround(c.end_s * fps)) - 1, first, frames - 1);
  return {first, last};
}

}  // namespace

std::vector<std::string> evalClipIds(const Dataset& data, const EvalItemOptions& options) {
  const std::vector<std::string>& ids = data.split(options.split);
  if (ids.empty())
    throw std::runtime_error(data.dir().string() + ": split '" + options.split +
                             "' has no clips (splits/" + options.split + ".txt)");
  if (options.max_texts <= 0 || options.max_texts >= static_cast<int>(ids.size())) return ids;
  // A seeded partial Fisher-Yates over positions, then back in split order.
  std::vector<size_t> order(ids.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  Rng rng = Rng::forStream(options.seed, 0xe7a1);
  for (int i = 0; i < options.max_texts; ++i) {
    const int j = i + rng.below(static_cast<int>(order.size()) - i);
    std::swap(order[i], order[j]);
  }
  order.resize(options.max_texts);
  std::sort(order.begin(), order.end());
  std::vector<std::string> out;
  for (size_t i : order) out.push_back(ids[i]);
  return out;
}

std::vector<EvalItem> evalItems(const Dataset& data, const std::vector<std::string>& clip_ids,
                                int repeat, const EvalItemOptions& options, int* skipped) {
  if (options.min_frames < kFramesPerToken || options.max_frames < options.min_frames)
    throw std::invalid_argument("evalItems: expected 4 <= min_frames <= max_frames");
  // Lengths are whole tokens, so a usable caption covers at least min_frames rounded up to 4.
  const int need = (options.min_frames + kFramesPerToken - 1) / kFramesPerToken * kFramesPerToken;
  std::vector<EvalItem> out;
  int skip = 0;
  for (size_t k = 0; k < clip_ids.size(); ++k) {
    const std::string& id = clip_ids[k];
    Rng rng = Rng::forStream(options.seed ^ (0x9e3779b97f4a7c15ull * (repeat + 1)), k);
    const auto meta = std::find_if(data.clips().begin(), data.clips().end(),
                                   [&](const ClipMeta& m) { return m.id == id; });
    if (meta == data.clips().end())
      throw std::runtime_error(data.dir().string() + ": clip '" + id +
                               "' of the split is not in meta.jsonl");
    const Species* species = data.species().find(meta->species);
    if (!species)
      throw std::runtime_error(data.dir().string() + ": clip '" + id + "' has species '" +
                               meta->species + "', which species.json does not list");
    // Usable captions: those covering enough frames.
    std::vector<Caption> captions;
    for (const Caption& c : data.readCaptions(id)) {
      const FrameRange r = captionFrames(c, meta->frames, meta->fps);
      if (r.last - r.first + 1 >= need) captions.push_back(c);
    }
    if (captions.empty()) {
      ++skip;
      continue;
    }
    const Caption& caption = captions[rng.below(static_cast<int>(captions.size()))];
    const MotionClip clip = data.readClip(id);
    const FrameRange range = captionFrames(caption, clip.frames, meta->fps);
    const int covered = range.last - range.first + 1;
    const int frames = std::min(covered, options.max_frames) / kFramesPerToken * kFramesPerToken;
    const int start = range.first + rng.below(covered - frames + 1);
    EvalItem item;
    item.clip_id = id;
    item.species = species->id;
    item.plan = species->plan;
    item.reference = species->bones;
    item.caption = caption.text;
    item.real = clipFrames(clip, {start, start + frames - 1});
    item.frames = frames;
    out.push_back(std::move(item));
  }
  if (skipped) *skipped = skip;
  return out;
}

}  // namespace xmogen
