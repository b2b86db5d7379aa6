// core/color_quantize.h: few colours come back exact, many colours come back close, every pixel
// gets its nearest palette entry, a still background keeps its indices, and the GIF made from
// the result decodes to the palette colours.
#include "core/color_quantize.h"

#include <algorithm>
#include <cstdlib>
#include <random>
#include <set>

#include <catch2/catch.hpp>

#include "gif_decode.h"

using namespace xmogen;

namespace {

Rgb quantized(const GifAnimation& a, size_t frame, int x, int y) {
  return a.palette[a.frames[frame].at(x, y)];
}

int dist2(Rgb a, Rgb b) {
  const int dr = a.r - b.r, dg = a.g - b.g, db = a.b - b.b;
  return dr * dr + dg * dg + db * db;
}

// A 2-D RGB gradient: red across, green down, blue against both; every pixel a distinct colour
// at this size (65536 of them), spread over a sheet through the RGB cube.
RgbImage gradient(int w, int h) {
  RgbImage img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img.set(x, y,
              {static_cast<uint8_t>(x * 255 / (w - 1)), static_cast<uint8_t>(y * 255 / (h - 1)),
               static_cast<uint8_t>(255 - (x + y) * 255 / (w + h - 2))});
  return img;
}

}  // namespace

TEST_CASE("quantizer keeps images of at most max_colours colours exact", "[quantize]") {
  // 256 colours in pairs one level apart: every pair shares a 5-bit histogram cell, so only the
  // exact path, not median cut, can keep them apart.
  std::vector<Rgb> colours;
  for (int i = 0; i < 128; ++i)
    for (int d = 0; d < 2; ++d)
      colours.push_back({static_cast<uint8_t>(i * 2 + d), static_cast<uint8_t>(255 - i),
                         static_cast<uint8_t>((i * 37) & 0xF8)});
  std::mt19937 rng(3);
  std::uniform_int_distribution<size_t> pick(0, colours.size() - 1);
  std::vector<RgbImage> frames(3, RgbImage(41, 29));
  for (RgbImage& f : frames)
    for (int y = 0; y < f.height; ++y)
      for (int x = 0; x < f.width; ++x) f.set(x, y, colours[pick(rng)]);
  frames[0].set(0, 0, colours[7]);

  const GifAnimation a = quantizeFrames(frames);
  CHECK(a.palette.size() == 256);
  CHECK(a.palette[0] == colours[7]);  // first appearance first: the GIF background index
  REQUIRE(a.frames.size() == 3);
  int bad = 0;
  for (size_t f = 0; f < frames.size(); ++f)
    for (int y = 0; y < 29; ++y)
      for (int x = 0; x < 41; ++x) bad += !(quantized(a, f, x, y) == frames[f].at(x, y));
  CHECK(bad == 0);

  // The same with a small limit: 5 colours into max_colours = 5.
  RgbImage few(10, 10, colours[0]);
  for (int i = 1; i < 5; ++i) few.set(i, i, colours[i]);
  const GifAnimation b = quantizeFrames({few}, 5);
  CHECK(b.palette.size() == 5);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 10; ++x) CHECK(quantized(b, 0, x, y) == few.at(x, y));
  // One colour too many: no longer exact, but no more entries than allowed.
  CHECK(quantizeFrames({few}, 4).palette.size() <= 4);
}

TEST_CASE("quantizer brings a many-colour gradient close with 256 colours", "[quantize]") {
  const RgbImage img = gradient(256, 256);
  const GifAnimation a = quantizeFrames({img});
  REQUIRE(a.palette.size() == 256);
  double sum = 0;
  int worst = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgb q = quantized(a, 0, x, y), c = img.at(x, y);
      for (int e : {std::abs(q.r - c.r), std::abs(q.g - c.g), std::abs(q.b - c.b)}) {
        sum += e;
        worst = std::max(worst, e);
      }
    }
  const double mae = sum / (3.0 * img.width * img.height);
  // The colours fill a 2-D sheet, so 256 boxes of equal pixel count tile it in cells about
  // s = 256 / sqrt(256) = 16 pixels on a side. Uniform over a cell, the error is s/4 on red
  // (across) and on green (down) and s/6 on blue (it follows (x + y) / 2): 0.22 s = 3.6 on
  // average over the channels (measured 3.5). The worst pixel sits near a cell's corner, half a
  // cell (8) from its mean on each channel, and box edges fall on 5-bit histogram cells, which
  // can stretch a box by up to 8 more: at most 16 (measured 9).
  INFO("mean absolute error " << mae << ", worst " << worst);
  CHECK(mae < 4);
  CHECK(worst <= 16);
  // Deterministic: the same frames give the same palette and indices.
  const GifAnimation again = quantizeFrames({img});
  CHECK(again.palette == a.palette);
  CHECK(again.frames[0].pixels == a.frames[0].pixels);
}

TEST_CASE("quantizer maps every pixel to its nearest palette colour", "[quantize]") {
  std::mt19937 rng(11);
  RgbImage noise(64, 48);
  for (uint8_t& v : noise.rgb) v = static_cast<uint8_t>(rng());
  for (int colours : {2, 17, 256}) {
    INFO(colours << " colours");
    const GifAnimation a = quantizeFrames({noise}, colours);
    REQUIRE(a.palette.size() == static_cast<size_t>(colours));
    int bad = 0;
    for (int y = 0; y < noise.height; ++y)
      for (int x = 0; x < noise.width; ++x) {
        const Rgb c = noise.at(x, y);
        int best = dist2(a.palette[0], c);
        for (const Rgb& p : a.palette) best = std::min(best, dist2(p, c));
        bad += dist2(quantized(a, 0, x, y), c) != best;
      }
    CHECK(bad == 0);
  }
}

TEST_CASE("quantizer keeps a still background's indices between frames", "[quantize]") {
  // No dithering: a pixel that keeps its colour keeps its index, so gif_writer's crop to
  // changes stores only the moving square.
  std::vector<RgbImage> frames;
  for (int t = 0; t < 4; ++t) {
    RgbImage f = gradient(120, 90);
    for (int y = 30; y < 40; ++y)
      for (int x = 10 + 20 * t; x < 20 + 20 * t; ++x) f.set(x, y, {250, 20, 20});
    frames.push_back(f);
  }
  const GifAnimation a = quantizeFrames(frames);
  for (size_t t = 1; t < frames.size(); ++t) {
    int changed_outside = 0;
    for (int y = 0; y < 90; ++y)
      for (int x = 0; x < 120; ++x)
        if (frames[t].at(x, y) == frames[t - 1].at(x, y))
          changed_outside += a.frames[t].at(x, y) != a.frames[t - 1].at(x, y);
    CHECK(changed_outside == 0);
  }
}

TEST_CASE("quantized frames encode to a GIF that decodes to the palette colours", "[quantize]") {
  std::vector<RgbImage> frames;
  for (int t = 0; t < 3; ++t) {
    RgbImage f = gradient(97, 61);
    for (int y = 20; y < 30; ++y)
      for (int x = 5 + 30 * t; x < 15 + 30 * t; ++x) f.set(x, y, {0, 0, 0});
    frames.push_back(f);
  }
  GifAnimation a = quantizeFrames(frames, 64);
  a.delays_cs = gifFrameDelays(3, 20);
  const test::DecodedGif g = test::decodeGif(encodeGif(a));
  REQUIRE(g.ok);
  REQUIRE(g.frames == 3);
  REQUIRE(g.width == 97);
  REQUIRE(g.height == 61);
  int bad = 0;
  for (int f = 0; f < 3; ++f)
    for (int y = 0; y < 61; ++y)
      for (int x = 0; x < 97; ++x) {
        const Rgb c = quantized(a, f, x, y);
        const uint8_t* d = g.pixel(f, x, y);
        bad += d[0] != c.r || d[1] != c.g || d[2] != c.b || d[3] != 255;
      }
  CHECK(bad == 0);
}

TEST_CASE("quantizer refuses invalid input naming the field", "[quantize]") {
  const std::vector<RgbImage> ok{RgbImage(8, 6), RgbImage(8, 6, {1, 2, 3})};
  REQUIRE_NOTHROW(quantizeFrames(ok, 2));
  REQUIRE_NOTHROW(quantizeFrames(ok, 256));
  for (int bad : {-1, 0, 1, 257}) {
    CHECK_THROWS_AS(quantizeFrames(ok, bad), std::invalid_argument);
    CHECK_THROWS_WITH(quantizeFrames(ok, bad),
                      Catch::Contains("max_colours") && Catch::Contains(std::to_string(bad)));
  }
  CHECK_THROWS_WITH(quantizeFrames({}), Catch::Contains("frames"));
  std::vector<RgbImage> f = ok;
  f.push_back(RgbImage(8, 7));
  CHECK_THROWS_AS(quantizeFrames(f), std::invalid_argument);
  CHECK_THROWS_WITH(quantizeFrames(f), Catch::Contains("frames[2]") && Catch::Contains("8x7"));
  f = ok;
  f[1].rgb.pop_back();
  CHECK_THROWS_WITH(quantizeFrames(f), Catch::Contains("frames[1].rgb") && Catch::Contains("143"));
  CHECK_THROWS_WITH(quantizeFrames({RgbImage(0, 5)}), Catch::Contains("frames[0]"));
  CHECK_THROWS_WITH(quantizeFrames({RgbImage(-3, 5)}), Catch::Contains("frames[0]"));
}
