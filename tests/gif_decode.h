// Decodes GIF and PNG files with stb_image (an independent decoder, so our encoders are checked
// against someone else's reading of the format). The stb implementation is compiled static into
// each test file that includes this header (static: several files of one binary may include it).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#define STBI_ONLY_GIF
#define STBI_ONLY_PNG
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#include <stb/stb_image.h>
#pragma GCC diagnostic pop

namespace xmogen::test {

struct DecodedGif {
  bool ok = false;
  std::string error;
  int width = 0, height = 0, frames = 0;
  std::vector<int> delays_ms;
  std::vector<uint8_t> rgba;  // frames * height * width * 4

  const uint8_t* pixel(int frame, int x, int y) const {
    return &rgba[((static_cast<size_t>(frame) * height + y) * width + x) * 4];
  }
};

inline DecodedGif decodeGif(const std::string& bytes) {
  DecodedGif g;
  int* delays = nullptr;
  int comp = 0;
  stbi_uc* data = stbi_load_gif_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()),
                                            static_cast<int>(bytes.size()), &delays, &g.width,
                                            &g.height, &g.frames, &comp, 4);
  if (!data) {
    g.error = stbi_failure_reason() ? stbi_failure_reason() : "unknown";
    return g;
  }
  g.ok = true;
  g.rgba.assign(data, data + static_cast<size_t>(g.frames) * g.width * g.height * 4);
  if (delays) g.delays_ms.assign(delays, delays + g.frames);
  stbi_image_free(data);
  STBI_FREE(delays);
  return g;
}

struct DecodedPng {
  bool ok = false;
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

inline DecodedPng decodePng(const std::string& bytes) {
  DecodedPng p;
  int comp = 0;
  stbi_uc* data =
      stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()),
                            static_cast<int>(bytes.size()), &p.width, &p.height, &comp, 3);
  if (!data) return p;
  p.ok = true;
  p.rgb.assign(data, data + static_cast<size_t>(p.width) * p.height * 3);
  stbi_image_free(data);
  return p;
}

}  // namespace xmogen::test
