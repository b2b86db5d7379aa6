// core/png_writer.h, full-colour images: the file is an 8-bit RGB PNG (colour type 2) of the
// image's size, stb_image reads back every pixel, writes are atomic, bad images are refused.
// (The palette-indexed writer is tested with the stick-figure renderer.)
#include "core/png_writer.h"

#include <filesystem>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "gif_decode.h"
#include "test_paths.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

uint32_t bigEndian32(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) v = v << 8 | static_cast<uint8_t>(s[at + i]);
  return v;
}

// Every pixel a different colour, so a swapped channel or a flipped row shows.
RgbImage pattern(int w, int h) {
  RgbImage img(w, h, {9, 9, 9});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img.set(
          x, y,
          {static_cast<uint8_t>(x * 7), static_cast<uint8_t>(y * 11), static_cast<uint8_t>(x ^ y)});
  return img;
}

}  // namespace

TEST_CASE("rgb png has the RGB header and decodes pixel for pixel", "[png]") {
  const RgbImage img = pattern(37, 23);
  CHECK(img.at(5, 3) == Rgb{35, 33, 6});
  const std::string png = encodePng(img);
  CHECK(png.substr(0, 8) == "\x89PNG\r\n\x1A\n");
  // IHDR first: length 13, width, height (big-endian), bit depth 8, colour type 2 (RGB).
  CHECK(bigEndian32(png, 8) == 13);
  CHECK(png.substr(12, 4) == "IHDR");
  CHECK(bigEndian32(png, 16) == 37);
  CHECK(bigEndian32(png, 20) == 23);
  CHECK(static_cast<uint8_t>(png[24]) == 8);
  CHECK(static_cast<uint8_t>(png[25]) == 2);

  const test::DecodedPng d = test::decodePng(png);
  REQUIRE(d.ok);
  CHECK(d.width == 37);
  CHECK(d.height == 23);
  CHECK(d.rgb == img.rgb);
  CHECK(test::decodePng(encodePng(RgbImage(1, 1, {200, 100, 50}))).rgb ==
        std::vector<uint8_t>{200, 100, 50});
}

TEST_CASE("rgb png refuses bad images naming the field", "[png]") {
  CHECK_THROWS_AS(encodePng(RgbImage()), std::invalid_argument);
  CHECK_THROWS_WITH(encodePng(RgbImage(0, 4)), Catch::Contains("image") && Catch::Contains("0x4"));
  RgbImage short_by_one = pattern(5, 4);
  short_by_one.rgb.pop_back();
  CHECK_THROWS_AS(encodePng(short_by_one), std::invalid_argument);
  CHECK_THROWS_WITH(encodePng(short_by_one),
                    Catch::Contains("image.rgb") && Catch::Contains("59") && Catch::Contains("60"));
}

TEST_CASE("rgb png writes atomically and leaves nothing on failure", "[png]") {
  const fs::path dir = test::freshTempPath("png_writer");
  fs::create_directories(dir);
  const RgbImage img = pattern(16, 9);
  writePng(dir / "a.png", img);
  CHECK(readFile(dir / "a.png") == encodePng(img));
  RgbImage bad = img;
  bad.rgb.clear();
  CHECK_THROWS_AS(writePng(dir / "b.png", bad), std::invalid_argument);
  CHECK_FALSE(fs::exists(dir / "b.png"));
  CHECK_THROWS_AS(writePng(dir / "a.png", bad), std::invalid_argument);
  CHECK(readFile(dir / "a.png") == encodePng(img));  // the old file is untouched
  fs::remove_all(dir);
}
