// Full-colour images: what the GL renderer reads back and what the RGB PNG writer and the colour
// quantiser (core/color_quantize.h, for GIF) take. Kept apart from IndexedImage because a
// shaded, antialiased render has far more colours than a GIF palette holds.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/indexed_image.h"

namespace xmogen {

// Validity: 1. width, height > 0; 2. rgb.size() == width * height * 3 (checked by the writers
// and the quantiser, which name the field).
struct RgbImage {
  int width = 0, height = 0;  // pixels
  std::vector<uint8_t> rgb;   // row-major, top row first, 3 bytes per pixel (r, g, b)

  RgbImage() = default;
  // A negative size allocates nothing (and stays invalid) rather than a huge buffer.
  RgbImage(int w, int h, Rgb fill = {}) : width(w), height(h) {
    const size_t n = static_cast<size_t>(std::max(w, 0)) * static_cast<size_t>(std::max(h, 0));
    rgb.reserve(n * 3);
    for (size_t i = 0; i < n; ++i) rgb.insert(rgb.end(), {fill.r, fill.g, fill.b});
  }
  Rgb at(int x, int y) const {
    const uint8_t* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
    return {p[0], p[1], p[2]};
  }
  void set(int x, int y, Rgb c) {
    uint8_t* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
};

}  // namespace xmogen
