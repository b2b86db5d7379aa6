// Palette-indexed images: what the software stick-figure renderer draws and what the GIF and PNG
// writers take. A fixed small palette keeps rendering exact and makes a colour quantiser
// unnecessary (the GIF format stores palette indices anyway).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace xmogen {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb& a, const Rgb& b) {
    return a.r == b.r && a.g == b.g && a.b == b.b;
  }
};

// Validity: 1. width, height > 0; 2. pixels.size() == width * height; 3. every index is below
// the size of the palette it is paired with (checked by the writers, which name the field).
struct IndexedImage {
  int width = 0, height = 0;    // pixels
  std::vector<uint8_t> pixels;  // row-major, top row first, palette indices

  IndexedImage() = default;
  IndexedImage(int w, int h, uint8_t fill = 0)
      : width(w), height(h), pixels(static_cast<size_t>(w) * h, fill) {}
  uint8_t at(int x, int y) const { return pixels[static_cast<size_t>(y) * width + x]; }
  uint8_t& at(int x, int y) { return pixels[static_cast<size_t>(y) * width + x]; }
};

}  // namespace xmogen
