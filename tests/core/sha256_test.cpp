#include "core/sha256.h"

#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"

using namespace xmogen;

// FIPS 180-4 example vectors (NIST CSRC "SHA256.pdf" and the SHAVS short/long messages).
TEST_CASE("sha256: the standard test vectors", "[sha]") {
  CHECK(sha256Hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha256Hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(sha256Hex(std::string(1000000, 'a')) ==
        "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("sha256: incremental updates across block edges equal one update", "[sha]") {
  std::string msg;
  for (int i = 0; i < 1000; ++i) msg += char(i * 31 + 7);
  const std::string whole = sha256Hex(msg);
  for (size_t chunk : {1, 3, 55, 56, 63, 64, 65, 127}) {
    Sha256 h;
    for (size_t at = 0; at < msg.size(); at += chunk)
      h.update(msg.data() + at, std::min(chunk, msg.size() - at));
    CHECK(h.hexDigest() == whole);
  }
  // A single changed bit changes the digest.
  std::string flipped = msg;
  flipped[500] ^= 1;
  CHECK(sha256Hex(flipped) != whole);
}

TEST_CASE("sha256: file hashing matches in-memory hashing and names a missing file", "[sha]") {
  const auto path = std::filesystem::temp_directory_path() / "xmogen_sha256_test.bin";
  const std::string bytes(200000, 'q');
  writeFileAtomically(path, bytes);
  CHECK(sha256File(path) == sha256Hex(bytes));
  std::filesystem::remove(path);
  CHECK_THROWS_WITH(sha256File(path), Catch::Contains("xmogen_sha256_test.bin"));
}
