// Palette-indexed or full-colour images as RGB PNGs (stb_image_write, the implementation compiled
// in png_writer.cpp and nowhere else), written atomically.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/indexed_image.h"
#include "core/rgb_image.h"

namespace xmogen {

// The PNG file's bytes. Throws std::invalid_argument naming the field for an empty image, a
// pixel count that is not width * height, or an index outside the palette.
std::string encodePng(const IndexedImage& image, const std::vector<Rgb>& palette);

// Encodes, then writes atomically (core/atomic_file.h): nothing is written on failure.
void writePng(const std::filesystem::path& path, const IndexedImage& image,
              const std::vector<Rgb>& palette);

// The same for a full-colour image (the GL renderer's). Throws std::invalid_argument naming the
// field for an empty image or an rgb byte count that is not width * height * 3.
std::string encodePng(const RgbImage& image);
void writePng(const std::filesystem::path& path, const RgbImage& image);

}  // namespace xmogen
