// SHA-256 (FIPS 180-4), written here so core/ needs no crypto library. Bundles record the digest
// of every tensor file so that a changed byte is caught at load time, with the file named.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace xmogen {

// Incremental hasher: update() any number of times, then hexDigest() or digest() once.
class Sha256 {
 public:
  Sha256();
  void update(const void* data, size_t bytes);
  void update(std::string_view bytes) { update(bytes.data(), bytes.size()); }
  // Finishes the hash; the object must not be updated afterwards.
  std::array<uint8_t, 32> digest();
  std::string hexDigest();  // 64 lower-case hex characters

 private:
  void compress(const uint8_t* block);
  std::array<uint32_t, 8> h_;
  std::array<uint8_t, 64> buffer_;
  size_t buffered_ = 0;       // bytes in buffer_
  uint64_t total_bytes_ = 0;  // message length so far
  bool finished_ = false;
};

std::string sha256Hex(std::string_view bytes);
// Streams the file in blocks; throws std::runtime_error naming the path when it cannot be read.
std::string sha256File(const std::filesystem::path& path);

}  // namespace xmogen
