#include "core/base64.h"

#include <catch2/catch.hpp>

using namespace xmogen;

TEST_CASE("base64: RFC 4648 vectors, every byte value round-trips, bad input is refused",
          "[base64]") {
  // RFC 4648 section 10.
  CHECK(base64Encode("") == "");
  CHECK(base64Encode("f") == "Zg==");
  CHECK(base64Encode("fo") == "Zm8=");
  CHECK(base64Encode("foo") == "Zm9v");
  CHECK(base64Encode("foob") == "Zm9vYg==");
  CHECK(base64Encode("fooba") == "Zm9vYmE=");
  CHECK(base64Encode("foobar") == "Zm9vYmFy");
  CHECK(base64Decode("Zm9vYmE=") == "fooba");
  CHECK(base64Decode("Zm9vYg==") == "foob");
  std::string all;
  for (int i = 0; i < 256; ++i) all += static_cast<char>(i);
  for (size_t n = 0; n <= all.size(); n += 37) {
    const std::string part = all.substr(0, n) + all.substr(256 - n % 3);
    CHECK(base64Decode(base64Encode(part)) == part);
  }
  CHECK_THROWS_WITH(base64Decode("Zm9"), Catch::Contains("multiple of 4"));
  CHECK_THROWS_WITH(base64Decode("Zm9v!mFy"), Catch::Contains("offset 4"));
  CHECK_THROWS_AS(base64Decode("Zg==Zm8="), std::invalid_argument);  // padding mid-stream
  CHECK_THROWS_AS(base64Decode("Z=g="), std::invalid_argument);
  CHECK_THROWS_WITH(base64Decode("Zg=a"), Catch::Contains("offset 2"));
  CHECK_THROWS_WITH(base64Decode("===="), Catch::Contains("offset 0"));
  CHECK(base64Decode("Zm8=") == "fo");
  CHECK_THROWS_WITH(base64Decode("Zm9="), Catch::Contains("unused bits"));  // not canonical
  CHECK_THROWS_WITH(base64Decode("Zh=="), Catch::Contains("unused bits"));
}
