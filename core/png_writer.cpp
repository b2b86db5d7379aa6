#include "core/png_writer.h"

#include <stdexcept>

#include "core/atomic_file.h"

// The one stb_image_write implementation of the code base, private to this file (static
// functions), so it cannot clash with Debian's libstb or a test's own stb implementation.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#define STBI_WRITE_NO_STDIO
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace xmogen {

namespace {

void appendBytes(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                             static_cast<size_t>(size));
}

void checkSize(int width, int height) {
  if (width < 1 || height < 1)
    throw std::invalid_argument("PNG image: size " + std::to_string(width) + "x" +
                                std::to_string(height) + ", expected at least 1x1");
}

// Colour type 2 (RGB, 8 bits per channel) from width * height * 3 bytes, top row first.
std::string encodeRgb(int width, int height, const uint8_t* rgb) {
  std::string out;
  if (!stbi_write_png_to_func(appendBytes, &out, width, height, 3, rgb, width * 3))
    throw std::runtime_error("PNG encoding failed");
  return out;
}

}  // namespace

std::string encodePng(const IndexedImage& image, const std::vector<Rgb>& palette) {
  checkSize(image.width, image.height);
  if (image.pixels.size() != static_cast<size_t>(image.width) * image.height)
    throw std::invalid_argument("PNG image.pixels: " + std::to_string(image.pixels.size()) +
                                ", expected width*height");
  std::vector<uint8_t> rgb(image.pixels.size() * 3);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    if (image.pixels[i] >= palette.size())
      throw std::invalid_argument("PNG image.pixels[" + std::to_string(i) + "]: index " +
                                  std::to_string(image.pixels[i]) + " outside the palette of " +
                                  std::to_string(palette.size()) + " colours");
    const Rgb c = palette[image.pixels[i]];
    rgb[3 * i] = c.r;
    rgb[3 * i + 1] = c.g;
    rgb[3 * i + 2] = c.b;
  }
  return encodeRgb(image.width, image.height, rgb.data());
}

std::string encodePng(const RgbImage& image) {
  checkSize(image.width, image.height);
  const size_t bytes = static_cast<size_t>(image.width) * image.height * 3;
  if (image.rgb.size() != bytes)
    throw std::invalid_argument("PNG image.rgb: " + std::to_string(image.rgb.size()) +
                                " bytes, expected width*height*3 = " + std::to_string(bytes));
  return encodeRgb(image.width, image.height, image.rgb.data());
}

void writePng(const std::filesystem::path& path, const IndexedImage& image,
              const std::vector<Rgb>& palette) {
  writeFileAtomically(path, encodePng(image, palette));
}

void writePng(const std::filesystem::path& path, const RgbImage& image) {
  writeFileAtomically(path, encodePng(image));
}

}  // namespace xmogen
