// Animated GIF89a encoder (our own): one global palette of up to 256 colours, palette-indexed
// frames, variable-width LZW (clear code at start, table reset when it reaches 4096 codes), the
// NETSCAPE2.0 loop extension, a delay per frame in centiseconds, and frames after the first
// cropped to what changed.
//
// Frame timing: GIF delays are whole centiseconds. At 20 fps (kFps) every delay is 5 cs, exact.
// For other rates gifFrameDelays() spreads the rounding so that frame i starts at
// round(100 * i / fps) cs: 30 fps gives 3,4,3,3,4,3,... (mean 3.33 cs, no drift); 24 fps gives
// 4,4,5,4,4,4 repeating (25 cs per 6 frames). Rates above 50 fps would need delays of 1 cs, which
// browsers and most viewers replace by 10 cs (playing 5-10x too slow), so gifFrameDelays() refuses
// fps > 50.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/indexed_image.h"

namespace xmogen {

// Validity (checked by encodeGif, each failure a std::invalid_argument naming the field):
//  1. frames is non-empty;
//  2. every frame is width x height with 1 <= width, height <= 65535 and pixels.size() == w * h;
//  3. 1 <= palette.size() <= 256;
//  4. every pixel index < palette.size();
//  5. delays_cs is empty (then every frame gets default_delay_cs) or has one entry per frame,
//     each in [0, 65535].
struct GifAnimation {
  std::vector<IndexedImage> frames;  // all the same size
  std::vector<Rgb> palette;          // global colour table (padded to a power of two on disk)
  std::vector<int> delays_cs;        // per-frame delay, centiseconds
  int default_delay_cs = 5;          // 20 fps
  int loop_count = 0;                // NETSCAPE2.0 repetitions; 0 = loop forever
  // Store each frame after the first as the rectangle where it differs from the previous one
  // (what a stick figure over a still floor needs: several times smaller files). Off: every
  // frame covers the screen.
  bool crop_to_changes = true;
};

// The GIF file's bytes.
std::string encodeGif(const GifAnimation& animation);

// Encodes, then writes atomically (core/atomic_file.h): on any failure, including invalid input,
// nothing is written and an existing file at `path` is untouched.
void writeGif(const std::filesystem::path& path, const GifAnimation& animation);

// Delays (centiseconds) of `frames` frames shown at `fps` without drift (see the header comment).
// Throws std::invalid_argument for fps outside (0, 50] or frames < 0.
std::vector<int> gifFrameDelays(int frames, double fps);

// The LZW-compressed image data of one frame as GIF stores it: the minimum code size byte
// followed by sub-blocks of at most 255 bytes and the zero-length terminator. Exposed for tests.
std::string encodeGifImageData(const std::vector<uint8_t>& indices, int min_code_size);

}  // namespace xmogen
