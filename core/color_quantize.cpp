#include "core/color_quantize.h"

#include <algorithm>
#include <climits>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace xmogen {

namespace {

uint32_t key24(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) << 16 | static_cast<uint32_t>(p[1]) << 8 | p[2];
}

void validate(const std::vector<RgbImage>& frames, int max_colours) {
  if (max_colours < 2 || max_colours > 256)
    throw std::invalid_argument("quantizeFrames max_colours: " + std::to_string(max_colours) +
                                ", expected 2 to 256");
  if (frames.empty())
    throw std::invalid_argument("quantizeFrames frames: empty, expected at least one");
  const int w = frames[0].width, h = frames[0].height;
  if (w < 1 || h < 1)
    throw std::invalid_argument("quantizeFrames frames[0]: size " + std::to_string(w) + "x" +
                                std::to_string(h) + ", expected at least 1x1");
  const size_t bytes = static_cast<size_t>(w) * h * 3;
  for (size_t i = 0; i < frames.size(); ++i) {
    const RgbImage& f = frames[i];
    const std::string field = "quantizeFrames frames[" + std::to_string(i) + "]";
    if (f.width != w || f.height != h)
      throw std::invalid_argument(field + ": size " + std::to_string(f.width) + "x" +
                                  std::to_string(f.height) + " differs from frames[0]'s " +
                                  std::to_string(w) + "x" + std::to_string(h));
    if (f.rgb.size() != bytes)
      throw std::invalid_argument(field + ".rgb: " + std::to_string(f.rgb.size()) +
                                  " bytes, expected width*height*3 = " + std::to_string(bytes));
  }
}

// One occupied cell of the 5-bit-per-channel histogram. Sums keep the full 8-bit values, so a
// box's mean is the mean of its real pixels, not of cell centres. 64-bit: long clips of big
// frames can pass 2^32 pixels.
struct Bin {
  uint16_t key = 0;  // r5 << 10 | g5 << 5 | b5
  uint64_t count = 0;
  uint64_t sum[3] = {0, 0, 0};
  int cell(int axis) const { return (key >> (10 - 5 * axis)) & 31; }
};

// bins[begin, end) and the axis (0 r, 1 g, 2 b) along which its cells spread most.
struct Box {
  size_t begin = 0, end = 0;
  uint64_t count = 0;
  int axis = 0, extent = 0;  // extent in 5-bit cells; 0: a single cell, cannot be split
};

Box makeBox(const std::vector<Bin>& bins, size_t begin, size_t end) {
  Box box{begin, end};
  int lo[3] = {31, 31, 31}, hi[3] = {0, 0, 0};
  for (size_t i = begin; i < end; ++i) {
    box.count += bins[i].count;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], bins[i].cell(a));
      hi[a] = std::max(hi[a], bins[i].cell(a));
    }
  }
  for (int a = 0; a < 3; ++a)
    if (hi[a] - lo[a] > box.extent) box.axis = a, box.extent = hi[a] - lo[a];
  return box;
}

// Splits the box holding the most error (pixel count * extent) until there are max_colours
// boxes or none can be split; returns the mean colour of each box.
std::vector<Rgb> medianCut(std::vector<Bin>& bins, int max_colours) {
  std::vector<Box> boxes{makeBox(bins, 0, bins.size())};
  while (static_cast<int>(boxes.size()) < max_colours) {
    size_t pick = boxes.size();
    uint64_t best = 0;
    for (size_t i = 0; i < boxes.size(); ++i)
      if (boxes[i].count * boxes[i].extent > best)
        pick = i, best = boxes[i].count * boxes[i].extent;
    if (pick == boxes.size()) break;  // every box is one cell
    const Box b = boxes[pick];
    const int axis = b.axis;
    // Total order (cell on the axis, then key): the same bins always sort the same way.
    std::sort(bins.begin() + b.begin, bins.begin() + b.end, [axis](const Bin& x, const Bin& y) {
      return x.cell(axis) != y.cell(axis) ? x.cell(axis) < y.cell(axis) : x.key < y.key;
    });
    // The pixel-weighted median, kept inside (begin, end) so both halves are non-empty.
    size_t split = b.begin + 1;
    uint64_t below = 0;
    for (size_t i = b.begin; i + 1 < b.end; ++i) {
      below += bins[i].count;
      split = i + 1;
      if (2 * below >= b.count) break;
    }
    // Move the cut to the nearest place where the axis cell changes (one exists: extent > 0),
    // so the two boxes do not overlap on that axis.
    auto same = [&](size_t i) { return bins[i - 1].cell(axis) == bins[i].cell(axis); };
    size_t lo = split, hi = split;
    while (lo > b.begin + 1 && same(lo)) --lo;
    while (hi + 1 < b.end && same(hi)) ++hi;
    split = !same(lo) && (same(hi) || split - lo <= hi - split) ? lo : hi;
    boxes[pick] = makeBox(bins, b.begin, split);
    boxes.push_back(makeBox(bins, split, b.end));
  }
  std::vector<Rgb> palette;
  for (const Box& box : boxes) {
    uint64_t sum[3] = {0, 0, 0};
    for (size_t i = box.begin; i < box.end; ++i)
      for (int a = 0; a < 3; ++a) sum[a] += bins[i].sum[a];
    auto mean = [&](int a) { return static_cast<uint8_t>((sum[a] + box.count / 2) / box.count); };
    palette.push_back({mean(0), mean(1), mean(2)});
  }
  return palette;
}

// Exact nearest palette entry (squared RGB distance, lowest index on a tie), searched among the
// candidates of the colour's 5-bit cell (an 8x8x8 box of colours). Candidates: the entries whose
// distance to the box can be no more than m, the smallest over entries of the distance to the
// box's farthest corner; every colour in the box has an entry within m, so the others can never
// be nearest. Typically a handful of the 256, found once per cell that occurs.
class NearestColour {
 public:
  explicit NearestColour(const std::vector<Rgb>& palette)
      : palette_(palette), first_(size_t{1} << 15, kUnknown), count_(size_t{1} << 15, 0) {}

  int find(const uint8_t* p) {
    const size_t cell = (p[0] >> 3) << 10 | (p[1] >> 3) << 5 | (p[2] >> 3);
    if (first_[cell] == kUnknown) addCandidates(cell, p);
    int best = INT_MAX, best_index = 0;
    for (uint32_t i = first_[cell]; i < first_[cell] + count_[cell]; ++i) {
      const Rgb& c = palette_[candidates_[i]];
      const int dr = c.r - p[0], dg = c.g - p[1], db = c.b - p[2];
      const int d = dr * dr + dg * dg + db * db;
      if (d < best) best = d, best_index = candidates_[i];  // ascending indices: lowest on a tie
    }
    return best_index;
  }

 private:
  static constexpr uint32_t kUnknown = UINT32_MAX;

  void addCandidates(size_t cell, const uint8_t* p) {
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) lo[a] = p[a] & ~7, hi[a] = lo[a] + 7;
    std::vector<int> near(palette_.size());
    int m = INT_MAX;
    for (size_t i = 0; i < palette_.size(); ++i) {
      const int c[3] = {palette_[i].r, palette_[i].g, palette_[i].b};
      int dmin = 0, dmax = 0;
      for (int a = 0; a < 3; ++a) {
        const int inside = std::max({lo[a] - c[a], c[a] - hi[a], 0});
        const int far = std::max(c[a] - lo[a], hi[a] - c[a]);
        dmin += inside * inside;
        dmax += far * far;
      }
      near[i] = dmin;
      m = std::min(m, dmax);
    }
    first_[cell] = static_cast<uint32_t>(candidates_.size());
    for (size_t i = 0; i < palette_.size(); ++i)
      if (near[i] <= m) candidates_.push_back(static_cast<uint8_t>(i));
    count_[cell] = static_cast<uint16_t>(candidates_.size() - first_[cell]);
  }

  const std::vector<Rgb>& palette_;
  std::vector<uint8_t> candidates_;  // palette indices, ascending within each cell
  std::vector<uint32_t> first_;      // per cell: offset into candidates_, kUnknown until used
  std::vector<uint16_t> count_;      // per cell: number of candidates
};

}  // namespace

GifAnimation quantizeFrames(const std::vector<RgbImage>& frames, int max_colours) {
  validate(frames, max_colours);
  const int w = frames[0].width, h = frames[0].height;
  const size_t pixels = static_cast<size_t>(w) * h;

  // Palette index + 1 of every 24-bit colour met so far (0: not yet). Keyed by the full colour,
  // not the 15-bit histogram cell: a 15-bit key would give every colour of a cell one index, so
  // two colours of a few-colour image sharing a cell would merge (no longer exact) and every
  // pixel could carry 7 more levels of error per channel. Each distinct colour is searched once.
  // 32 MiB for the call, less than 100 frames of 480x360 take themselves.
  std::vector<uint16_t> index_of(size_t{1} << 24, 0);

  // Few colours: take them as they are, in order of first appearance.
  std::vector<uint32_t> seen;
  auto collectDistinct = [&] {
    for (const RgbImage& f : frames)
      for (size_t i = 0; i < pixels; ++i) {
        uint16_t& slot = index_of[key24(&f.rgb[3 * i])];
        if (slot) continue;
        if (static_cast<int>(seen.size()) == max_colours) return false;
        seen.push_back(key24(&f.rgb[3 * i]));
        slot = static_cast<uint16_t>(seen.size());
      }
    return true;
  };
  GifAnimation out;
  if (collectDistinct()) {
    for (uint32_t k : seen)
      out.palette.push_back(
          {static_cast<uint8_t>(k >> 16), static_cast<uint8_t>(k >> 8), static_cast<uint8_t>(k)});
  } else {
    for (uint32_t k : seen) index_of[k] = 0;
    std::vector<Bin> cells(size_t{1} << 15);
    for (const RgbImage& f : frames)
      for (size_t i = 0; i < pixels; ++i) {
        const uint8_t* p = &f.rgb[3 * i];
        Bin& bin = cells[(p[0] >> 3) << 10 | (p[1] >> 3) << 5 | (p[2] >> 3)];
        ++bin.count;
        for (int a = 0; a < 3; ++a) bin.sum[a] += p[a];
      }
    std::vector<Bin> bins;
    for (size_t k = 0; k < cells.size(); ++k)
      if (cells[k].count) {
        bins.push_back(cells[k]);
        bins.back().key = static_cast<uint16_t>(k);
      }
    out.palette = medianCut(bins, max_colours);
  }

  NearestColour nearest(out.palette);
  for (const RgbImage& f : frames) {
    IndexedImage img(w, h);
    for (size_t i = 0; i < pixels; ++i) {
      uint16_t& slot = index_of[key24(&f.rgb[3 * i])];
      if (!slot) slot = static_cast<uint16_t>(nearest.find(&f.rgb[3 * i]) + 1);
      img.pixels[i] = static_cast<uint8_t>(slot - 1);
    }
    out.frames.push_back(std::move(img));
  }
  return out;
}

}  // namespace xmogen
