// core/gif_writer.h: our GIF89a encoder read back by stb_image, pixel for pixel.
#include "core/gif_writer.h"

#include <filesystem>
#include <random>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "gif_decode.h"
#include "test_paths.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

// Distinct colours, so that a decoded RGB value names exactly one index.
std::vector<Rgb> distinctPalette(int n) {
  std::vector<Rgb> p;
  for (int i = 0; i < n; ++i)
    p.push_back({static_cast<uint8_t>(i), static_cast<uint8_t>(255 - i),
                 static_cast<uint8_t>((i * 37) & 0xFF)});
  return p;
}

IndexedImage noise(int w, int h, int colours, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, colours - 1);
  IndexedImage f(w, h);
  for (uint8_t& p : f.pixels) p = static_cast<uint8_t>(pick(rng));
  return f;
}

// Every frame decoded by stb equals palette[index] at every pixel; returns mismatches.
int mismatches(const GifAnimation& a, const test::DecodedGif& g) {
  int bad = 0;
  for (int f = 0; f < g.frames; ++f)
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        const Rgb c = a.palette[a.frames[f].at(x, y)];
        const uint8_t* d = g.pixel(f, x, y);
        bad += d[0] != c.r || d[1] != c.g || d[2] != c.b || d[3] != 255;
      }
  return bad;
}

// A strict LZW decoder of one image-data block (min code size byte, sub-blocks, terminator),
// written from the GIF89a specification: unlike stb_image it insists that the end-of-information
// code comes, at the width the specification dictates, right after the last pixel, and that
// nothing follows it. Returns false on any deviation.
bool strictLzwDecode(const std::string& data, size_t pixels, std::vector<uint8_t>* out) {
  if (data.empty()) return false;
  const int min_size = static_cast<uint8_t>(data[0]);
  std::string bytes;
  size_t pos = 1;
  while (true) {
    if (pos >= data.size()) return false;
    const size_t n = static_cast<uint8_t>(data[pos++]);
    if (n == 0) break;
    if (pos + n > data.size()) return false;
    bytes.append(data, pos, n);
    pos += n;
  }
  if (pos != data.size()) return false;
  const int clear = 1 << min_size, eoi = clear + 1;
  std::vector<std::vector<uint8_t>> table;
  auto reset = [&] {
    table.assign(static_cast<size_t>(clear + 2), {});
    for (int i = 0; i < clear; ++i) table[i] = {static_cast<uint8_t>(i)};
  };
  reset();
  int width = min_size + 1, prev = -1;
  size_t bit = 0;
  out->clear();
  while (true) {
    if (bit + width > bytes.size() * 8) return false;
    int code = 0;
    for (int i = 0; i < width; ++i, ++bit)
      code |= ((static_cast<uint8_t>(bytes[bit / 8]) >> (bit % 8)) & 1) << i;
    if (code == clear) {
      reset();
      width = min_size + 1;
      prev = -1;
      continue;
    }
    if (code == eoi) break;
    std::vector<uint8_t> entry;
    if (code < static_cast<int>(table.size()) && !table[code].empty()) {
      entry = table[code];
    } else if (code == static_cast<int>(table.size()) && prev >= 0) {
      entry = table[prev];
      entry.push_back(table[prev][0]);
    } else {
      return false;
    }
    if (prev >= 0 && table.size() < 4096) {
      std::vector<uint8_t> added = table[prev];
      added.push_back(entry[0]);
      table.push_back(added);
      if (table.size() == (size_t{1} << width) && width < 12) ++width;
    }
    out->insert(out->end(), entry.begin(), entry.end());
    prev = code;
  }
  // Only the padding bits of the last byte may follow the end code.
  return out->size() == pixels && (bit + 7) / 8 == bytes.size();
}

}  // namespace

TEST_CASE("gif writer round-trips indexed frames through stb_image", "[gif]") {
  GifAnimation a;
  a.palette = distinctPalette(5);  // padded to an 8-colour table on disk
  for (int f = 0; f < 3; ++f) {
    IndexedImage img(37, 23);
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) img.at(x, y) = static_cast<uint8_t>((x / 4 + y + f) % 5);
    a.frames.push_back(img);
  }
  a.delays_cs = {5, 7, 20};
  const std::string bytes = encodeGif(a);
  CHECK(bytes.substr(0, 6) == "GIF89a");
  CHECK(bytes.back() == '\x3B');
  // NETSCAPE2.0 block, loop forever.
  const size_t loop = bytes.find("NETSCAPE2.0");
  REQUIRE(loop != std::string::npos);
  CHECK(bytes.substr(loop + 11, 5) == std::string("\x03\x01\x00\x00\x00", 5));

  const test::DecodedGif g = test::decodeGif(bytes);
  REQUIRE(g.ok);
  CHECK(g.frames == 3);
  CHECK(g.width == 37);
  CHECK(g.height == 23);
  CHECK(g.delays_ms == std::vector<int>{50, 70, 200});
  CHECK(mismatches(a, g) == 0);
}

TEST_CASE("gif writer LZW survives table resets on big noisy frames", "[gif]") {
  // Noise compresses badly: about one code per pixel or two, so these frames need many more
  // than 4096 codes and the encoder must emit clear codes and restart at the minimum width.
  for (int colours : {2, 3, 16, 100, 256}) {
    INFO("palette of " << colours);
    GifAnimation a;
    a.palette = distinctPalette(colours);
    a.frames.push_back(noise(311, 197, colours, 7 + colours));
    IndexedImage runs(311, 197);  // long runs: long strings, few codes
    for (size_t i = 0; i < runs.pixels.size(); ++i)
      runs.pixels[i] = static_cast<uint8_t>((i / 1000) % colours);
    a.frames.push_back(runs);
    a.frames.push_back(noise(311, 197, colours, 99));
    const std::string data = encodeGifImageData(a.frames[0].pixels, colours <= 4 ? 2 : 8);
    // Codes are at most 12 bits, so more than 6144 bytes of data means more than 4096 codes:
    // the table must have been reset at least once.
    CHECK(data.size() > 4096 * 12 / 8);
    const test::DecodedGif g = test::decodeGif(encodeGif(a));
    REQUIRE(g.ok);
    CHECK(g.frames == 3);
    CHECK(mismatches(a, g) == 0);
  }
}

TEST_CASE("gif writer handles every palette size and tiny frames", "[gif]") {
  for (int colours : {1, 2, 4, 5, 8, 9, 17, 64, 65, 128, 129, 255}) {
    INFO("palette of " << colours);
    GifAnimation a;
    a.palette = distinctPalette(colours);
    a.frames = {noise(1, 1, colours, 1), noise(1, 1, colours, 2), noise(1, 1, colours, 3)};
    GifAnimation b = a;
    b.frames = {noise(129, 65, colours, 4)};
    for (const GifAnimation* anim : {&a, &b}) {
      const test::DecodedGif g = test::decodeGif(encodeGif(*anim));
      REQUIRE(g.ok);
      CHECK(g.frames == static_cast<int>(anim->frames.size()));
      CHECK(mismatches(*anim, g) == 0);
    }
  }
}

TEST_CASE("gif writer refuses invalid animations naming the field", "[gif]") {
  GifAnimation ok;
  ok.palette = distinctPalette(4);
  ok.frames = {IndexedImage(8, 6, 1), IndexedImage(8, 6, 3)};
  REQUIRE_NOTHROW(encodeGif(ok));

  GifAnimation a = ok;
  a.frames.clear();
  CHECK_THROWS_AS(encodeGif(a), std::invalid_argument);
  CHECK_THROWS_WITH(encodeGif(a), Catch::Contains("frames"));
  a = ok;
  a.frames[1] = IndexedImage(8, 7, 0);
  CHECK_THROWS_WITH(encodeGif(a), Catch::Contains("frames[1]") && Catch::Contains("8x7"));
  a = ok;
  a.palette = distinctPalette(257);
  CHECK_THROWS_AS(encodeGif(a), std::invalid_argument);
  CHECK_THROWS_WITH(encodeGif(a), Catch::Contains("palette") && Catch::Contains("257"));
  a.palette.clear();
  CHECK_THROWS_WITH(encodeGif(a), Catch::Contains("palette"));
  a = ok;
  a.frames[1].at(5, 2) = 4;
  CHECK_THROWS_AS(encodeGif(a), std::invalid_argument);
  CHECK_THROWS_WITH(encodeGif(a), Catch::Contains("frames[1].pixels[21]") &&
                                      Catch::Contains("index 4") && Catch::Contains("palette"));
  a = ok;
  a.delays_cs = {5};
  CHECK_THROWS_WITH(encodeGif(a), Catch::Contains("delays_cs"));
  a.delays_cs = {5, 70000};
  CHECK_THROWS_WITH(encodeGif(a), Catch::Contains("delays_cs[1]"));
}

TEST_CASE("gif writer writes atomically and leaves nothing on failure", "[gif]") {
  const fs::path dir = test::freshTempPath("gif_writer");
  fs::create_directories(dir);
  GifAnimation ok;
  ok.palette = distinctPalette(3);
  ok.frames = {IndexedImage(4, 4, 2)};
  writeGif(dir / "a.gif", ok);
  const std::string before = readFile(dir / "a.gif");
  CHECK(test::decodeGif(before).ok);

  GifAnimation bad = ok;
  bad.frames[0].at(0, 0) = 9;
  CHECK_THROWS_AS(writeGif(dir / "a.gif", bad), std::invalid_argument);
  CHECK_THROWS_AS(writeGif(dir / "b.gif", bad), std::invalid_argument);
  CHECK(readFile(dir / "a.gif") == before);
  CHECK(!fs::exists(dir / "b.gif"));
  CHECK_THROWS_AS(writeGif(dir / "missing" / "c.gif", ok), std::runtime_error);
  // Only a.gif: no temporary files left behind.
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);
  fs::remove_all(dir);
}

TEST_CASE("gif frame delays are whole centiseconds without drift", "[gif]") {
  CHECK(gifFrameDelays(7, 20) == std::vector<int>(7, 5));
  CHECK(gifFrameDelays(6, 30) == std::vector<int>{3, 4, 3, 3, 4, 3});
  CHECK(gifFrameDelays(8, 24) == std::vector<int>{4, 4, 5, 4, 4, 4, 4, 4});
  for (double fps : {10.0, 12.5, 24.0, 25.0, 30.0, 50.0}) {
    const std::vector<int> d = gifFrameDelays(300, fps);
    int total = 0;
    for (int v : d) total += v;
    CHECK(total == Approx(300 * 100 / fps).margin(0.5));  // start of frame 300 rounded once
    CHECK(*std::min_element(d.begin(), d.end()) >= 2);
  }
  CHECK_THROWS_AS(gifFrameDelays(10, 60), std::invalid_argument);
  CHECK_THROWS_AS(gifFrameDelays(10, 0), std::invalid_argument);
}

TEST_CASE("gif writer stores only what changed between frames", "[gif]") {
  GifAnimation a;
  a.palette = distinctPalette(16);
  const IndexedImage floor = noise(200, 150, 16, 5);
  for (int f = 0; f < 6; ++f) {
    IndexedImage img = floor;
    for (int y = 40; y < 60; ++y)  // a small square moving right; frame 3 repeats frame 2
      for (int x = 0; x < 20; ++x) img.at(10 + 30 * std::min(f, 2 + (f > 3)) + x, y) = 15;
    a.frames.push_back(img);
  }
  const std::string cropped = encodeGif(a);
  a.crop_to_changes = false;
  const std::string full = encodeGif(a);
  CHECK(cropped.size() * 3 < full.size());
  for (const std::string* bytes : {&cropped, &full}) {
    const test::DecodedGif g = test::decodeGif(*bytes);
    REQUIRE(g.ok);
    CHECK(g.frames == 6);
    CHECK(mismatches(a, g) == 0);
  }
}

TEST_CASE("gif writer LZW code widths and end code follow the specification exactly", "[gif]") {
  // Every length up to 1500 pixels crosses each code-width change (and the end code lands on
  // each side of one); the long ones cross table resets.
  for (int colours : {2, 4, 7, 16, 256}) {
    const int min_size = colours <= 4 ? 2 : (colours <= 16 ? 4 : 8);
    for (size_t n : {size_t{1}, size_t{2}, size_t{3}, size_t{50000}})
      for (int kind = 0; kind < 2; ++kind) {
        const IndexedImage img = noise(static_cast<int>(n), 1, kind ? 1 : colours, 11);
        std::vector<uint8_t> back;
        CHECK(strictLzwDecode(encodeGifImageData(img.pixels, min_size), n, &back));
        CHECK(back == img.pixels);
      }
    const IndexedImage long_noise = noise(1500, 1, colours, 3);
    int failures = 0;
    for (size_t n = 1; n <= long_noise.pixels.size(); ++n) {
      const std::vector<uint8_t> px(long_noise.pixels.begin(), long_noise.pixels.begin() + n);
      std::vector<uint8_t> back;
      failures += !strictLzwDecode(encodeGifImageData(px, min_size), n, &back) || back != px;
    }
    CHECK(failures == 0);
  }
}
