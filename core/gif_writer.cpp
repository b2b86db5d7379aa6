#include "core/gif_writer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/atomic_file.h"

namespace xmogen {

namespace {

constexpr int kMaxCodes = 4096;  // 12-bit codes: the table is reset when it is full

void putU16(std::string& out, int v) {
  out.push_back(static_cast<char>(v & 0xFF));
  out.push_back(static_cast<char>((v >> 8) & 0xFF));
}

// Packs codes LSB-first into 255-byte sub-blocks.
class BitSink {
 public:
  explicit BitSink(std::string& out) : out_(out) {}
  void put(int code, int width) {
    bits_ |= static_cast<uint32_t>(code) << count_;
    count_ += width;
    while (count_ >= 8) {
      pushByte(static_cast<uint8_t>(bits_ & 0xFF));
      bits_ >>= 8;
      count_ -= 8;
    }
  }
  void finish() {
    if (count_ > 0) pushByte(static_cast<uint8_t>(bits_ & 0xFF));
    bits_ = 0;
    count_ = 0;
    flushBlock();
    out_.push_back('\0');  // block terminator
  }

 private:
  void pushByte(uint8_t b) {
    block_[block_size_++] = b;
    if (block_size_ == 255) flushBlock();
  }
  void flushBlock() {
    if (block_size_ == 0) return;
    out_.push_back(static_cast<char>(block_size_));
    out_.append(reinterpret_cast<const char*>(block_), block_size_);
    block_size_ = 0;
  }
  std::string& out_;
  uint32_t bits_ = 0;
  int count_ = 0;
  uint8_t block_[255];
  int block_size_ = 0;
};

// String table of the encoder: (prefix code, next index) -> code, open addressing with a
// generation stamp so that a reset costs nothing.
class LzwTable {
 public:
  LzwTable() : keys_(kSlots), codes_(kSlots), stamps_(kSlots, 0) {}
  void reset() { ++generation_; }
  // Returns the code of prefix+byte or -1; `slot` receives where to insert it.
  int find(int prefix, int byte, size_t* slot) const {
    const uint32_t key = (static_cast<uint32_t>(prefix) << 8) | static_cast<uint32_t>(byte);
    size_t i = (key * 2654435761u) >> (32 - kBits);
    while (stamps_[i] == generation_) {
      if (keys_[i] == key) return codes_[i];
      i = (i + 1) & (kSlots - 1);
    }
    *slot = i;
    return -1;
  }
  void insert(size_t slot, int prefix, int byte, int code) {
    keys_[slot] = (static_cast<uint32_t>(prefix) << 8) | static_cast<uint32_t>(byte);
    codes_[slot] = static_cast<uint16_t>(code);
    stamps_[slot] = generation_;
  }

 private:
  static constexpr int kBits = 13;  // 8192 slots for at most 4096 entries: load <= 1/2
  static constexpr size_t kSlots = size_t{1} << kBits;
  std::vector<uint32_t> keys_;
  std::vector<uint16_t> codes_;
  std::vector<uint32_t> stamps_;
  uint32_t generation_ = 1;
};

// Smallest b >= 1 with 2^b >= n.
int bitsFor(size_t n) {
  int b = 1;
  while ((size_t{1} << b) < n) ++b;
  return b;
}

// Smallest rectangle holding every pixel where `cur` differs from `prev`; a single pixel when
// nothing changed (a GIF frame cannot be empty).
void changedRect(const IndexedImage& prev, const IndexedImage& cur, int* x0, int* y0, int* x1,
                 int* y1) {
  *x0 = cur.width;
  *y0 = cur.height;
  *x1 = -1;
  *y1 = -1;
  for (int y = 0; y < cur.height; ++y)
    for (int x = 0; x < cur.width; ++x)
      if (prev.at(x, y) != cur.at(x, y)) {
        *x0 = std::min(*x0, x);
        *x1 = std::max(*x1, x);
        *y0 = std::min(*y0, y);
        *y1 = std::max(*y1, y);
      }
  if (*x1 < 0) *x0 = *y0 = *x1 = *y1 = 0;
}

void validate(const GifAnimation& a) {
  if (a.frames.empty()) throw std::invalid_argument("GIF frames: empty, expected at least one");
  if (a.palette.empty() || a.palette.size() > 256)
    throw std::invalid_argument("GIF palette: " + std::to_string(a.palette.size()) +
                                " colours, expected 1 to 256");
  const int w = a.frames[0].width, h = a.frames[0].height;
  if (w < 1 || h < 1 || w > 65535 || h > 65535)
    throw std::invalid_argument("GIF frames[0]: size " + std::to_string(w) + "x" +
                                std::to_string(h) + ", expected 1..65535 each");
  for (size_t i = 0; i < a.frames.size(); ++i) {
    const IndexedImage& f = a.frames[i];
    const std::string field = "GIF frames[" + std::to_string(i) + "]";
    if (f.width != w || f.height != h)
      throw std::invalid_argument(field + ": size " + std::to_string(f.width) + "x" +
                                  std::to_string(f.height) + " differs from frames[0]'s " +
                                  std::to_string(w) + "x" + std::to_string(h));
    if (f.pixels.size() != static_cast<size_t>(w) * h)
      throw std::invalid_argument(
          field + ": " + std::to_string(f.pixels.size()) +
          " pixels, expected width*height = " + std::to_string(static_cast<size_t>(w) * h));
    for (size_t p = 0; p < f.pixels.size(); ++p)
      if (f.pixels[p] >= a.palette.size())
        throw std::invalid_argument(field + ".pixels[" + std::to_string(p) + "]: index " +
                                    std::to_string(f.pixels[p]) + " outside the palette of " +
                                    std::to_string(a.palette.size()) + " colours");
  }
  if (!a.delays_cs.empty() && a.delays_cs.size() != a.frames.size())
    throw std::invalid_argument("GIF delays_cs: " + std::to_string(a.delays_cs.size()) +
                                " entries for " + std::to_string(a.frames.size()) + " frames");
  auto checkDelay = [](int d, const std::string& field) {
    if (d < 0 || d > 65535)
      throw std::invalid_argument(field + ": " + std::to_string(d) + " cs, expected 0..65535");
  };
  checkDelay(a.default_delay_cs, "GIF default_delay_cs");
  for (size_t i = 0; i < a.delays_cs.size(); ++i)
    checkDelay(a.delays_cs[i], "GIF delays_cs[" + std::to_string(i) + "]");
  if (a.loop_count < 0 || a.loop_count > 65535)
    throw std::invalid_argument("GIF loop_count: " + std::to_string(a.loop_count) +
                                ", expected 0..65535");
}

}  // namespace

std::string encodeGifImageData(const std::vector<uint8_t>& indices, int min_code_size) {
  if (min_code_size < 2 || min_code_size > 8)
    throw std::invalid_argument("GIF min_code_size: " + std::to_string(min_code_size) +
                                ", expected 2..8");
  const int clear = 1 << min_code_size, eoi = clear + 1;
  for (size_t i = 0; i < indices.size(); ++i)
    if (indices[i] >= clear)
      throw std::invalid_argument("GIF indices[" + std::to_string(i) +
                                  "]: " + std::to_string(indices[i]) +
                                  " does not fit min_code_size " + std::to_string(min_code_size));
  std::string out(1, static_cast<char>(min_code_size));
  BitSink sink(out);
  LzwTable table;
  int width = min_code_size + 1, next = clear + 2;
  sink.put(clear, width);
  if (indices.empty()) {
    sink.put(eoi, width);
    sink.finish();
    return out;
  }
  int prefix = indices[0];
  for (size_t i = 1; i < indices.size(); ++i) {
    const int c = indices[i];
    size_t slot = 0;
    const int code = table.find(prefix, c, &slot);
    if (code >= 0) {
      prefix = code;
      continue;
    }
    sink.put(prefix, width);
    table.insert(slot, prefix, c, next++);
    // The decoder builds each entry one code later than we do, so it widens its codes when
    // its own next code reaches 2^width, which is when ours passes it.
    if (next > (1 << width) && width < 12) ++width;
    if (next == kMaxCodes) {
      // Full table: reset it rather than keep coding with a frozen table (simpler for
      // decoders, and every decoder handles a clear at 12 bits).
      sink.put(clear, width);
      table.reset();
      width = min_code_size + 1;
      next = clear + 2;
    }
    prefix = c;
  }
  sink.put(prefix, width);
  // The decoder adds one more entry on reading that last code; widen if it reaches 2^width.
  if (next >= (1 << width) && width < 12) ++width;
  sink.put(eoi, width);
  sink.finish();
  return out;
}

std::string encodeGif(const GifAnimation& a) {
  validate(a);
  const int w = a.frames[0].width, h = a.frames[0].height;
  const int bits = bitsFor(a.palette.size());  // colour table of 2^bits entries
  const int min_code_size = bits < 2 ? 2 : bits;
  std::string out = "GIF89a";
  // Logical screen descriptor: global colour table present, colour resolution and table size.
  putU16(out, w);
  putU16(out, h);
  out.push_back(static_cast<char>(0x80 | ((bits - 1) << 4) | (bits - 1)));
  out.push_back('\0');  // background colour index
  out.push_back('\0');  // pixel aspect ratio: unspecified (square)
  for (size_t i = 0; i < (size_t{1} << bits); ++i) {
    const Rgb c = i < a.palette.size() ? a.palette[i] : Rgb{};
    out.push_back(static_cast<char>(c.r));
    out.push_back(static_cast<char>(c.g));
    out.push_back(static_cast<char>(c.b));
  }
  // NETSCAPE2.0 application extension: loop count.
  out += "\x21\xFF\x0B";
  out += "NETSCAPE2.0";
  out += "\x03\x01";
  putU16(out, a.loop_count);
  out.push_back('\0');
  for (size_t i = 0; i < a.frames.size(); ++i) {
    // Graphic control extension: disposal 1 (leave in place; every frame covers the screen),
    // no transparency, the frame's delay.
    out += "\x21\xF9\x04";
    out.push_back(static_cast<char>(1 << 2));
    putU16(out, a.delays_cs.empty() ? a.default_delay_cs : a.delays_cs[i]);
    out.push_back('\0');
    out.push_back('\0');
    // Image descriptor, no local colour table, not interlaced. With crop_to_changes a frame
    // after the first stores only the rectangle where it differs from the one before; the rest
    // stays on screen (disposal 1).
    int x0 = 0, y0 = 0, x1 = w - 1, y1 = h - 1;
    if (a.crop_to_changes && i > 0) changedRect(a.frames[i - 1], a.frames[i], &x0, &y0, &x1, &y1);
    out.push_back('\x2C');
    putU16(out, x0);
    putU16(out, y0);
    putU16(out, x1 - x0 + 1);
    putU16(out, y1 - y0 + 1);
    out.push_back('\0');
    if (x0 == 0 && y0 == 0 && x1 == w - 1 && y1 == h - 1) {
      out += encodeGifImageData(a.frames[i].pixels, min_code_size);
      continue;
    }
    std::vector<uint8_t> part;
    part.reserve(static_cast<size_t>(x1 - x0 + 1) * (y1 - y0 + 1));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) part.push_back(a.frames[i].at(x, y));
    out += encodeGifImageData(part, min_code_size);
  }
  out.push_back('\x3B');  // trailer
  return out;
}

void writeGif(const std::filesystem::path& path, const GifAnimation& animation) {
  writeFileAtomically(path, encodeGif(animation));
}

std::vector<int> gifFrameDelays(int frames, double fps) {
  if (!(fps > 0) || fps > 50)
    throw std::invalid_argument("GIF fps: " + std::to_string(fps) +
                                ", expected (0, 50] (GIF delays are whole centiseconds and "
                                "viewers slow down delays under 2 cs)");
  if (frames < 0) throw std::invalid_argument("GIF frames: negative count");
  std::vector<int> delays(static_cast<size_t>(frames));
  for (int i = 0; i < frames; ++i)
    delays[i] = static_cast<int>(std::lround(100.0 * (i + 1) / fps) - std::lround(100.0 * i / fps));
  return delays;
}

}  // namespace xmogen
