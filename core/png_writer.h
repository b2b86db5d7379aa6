// One palette-indexed image as an RGB PNG (stb_image_write, the implementation compiled in
// png_writer.cpp and nowhere else), written atomically.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/indexed_image.h"

namespace xmogen {

// The PNG file's bytes. Throws std::invalid_argument naming the field for an empty image, a
// pixel count that is not width * height, or an index outside the palette.
std::string encodePng(const IndexedImage& image, const std::vector<Rgb>& palette);

// Encodes, then writes atomically (core/atomic_file.h): nothing is written on failure.
void writePng(const std::filesystem::path& path, const IndexedImage& image,
              const std::vector<Rgb>& palette);

}  // namespace xmogen
