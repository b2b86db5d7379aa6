#include "core/utf8_text.h"

#include <catch2/catch.hpp>

using namespace xmogen;

TEST_CASE("utf8: a prefix of N characters is cut between characters", "[utf8]") {
  const std::string s = "t\xc3\xa9\xe6\x97\xa5\xf0\x9f\x90\x85!";  // t, é, 日, 🐅, !
  CHECK(utf8Prefix(s, 0).empty());
  CHECK(utf8Prefix(s, 1) == "t");
  CHECK(utf8Prefix(s, 2) == "t\xc3\xa9");
  CHECK(utf8Prefix(s, 3) == "t\xc3\xa9\xe6\x97\xa5");
  CHECK(utf8Prefix(s, 4) == "t\xc3\xa9\xe6\x97\xa5\xf0\x9f\x90\x85");
  CHECK(utf8Prefix(s, 5) == s);
  CHECK(utf8Prefix(s, 50) == s);
  for (size_t n = 0; n <= 6; ++n) CHECK(invalidUtf8Offset(utf8Prefix(s, n)) == std::string::npos);
  // It stops before a malformed sequence, so the result is valid whatever the input.
  CHECK(utf8Prefix("ab\xc3", 5) == "ab");
  CHECK(utf8Prefix("ab\xff"
                   "cd",
                   5) == "ab");
}

TEST_CASE("utf8: the first malformed byte is found", "[utf8]") {
  CHECK(invalidUtf8Offset("") == std::string::npos);
  CHECK(invalidUtf8Offset("plain ascii") == std::string::npos);
  CHECK(invalidUtf8Offset("t\xc3\xa9") == std::string::npos);
  CHECK(invalidUtf8Offset("t\xc3") == 1);             // truncated
  CHECK(invalidUtf8Offset("ab\xc3(") == 2);           // bad continuation
  CHECK(invalidUtf8Offset("\xc0\xaf") == 0);          // overlong "/"
  CHECK(invalidUtf8Offset("x\xed\xa0\x80") == 1);     // a surrogate
  CHECK(invalidUtf8Offset("\xf4\x90\x80\x80") == 0);  // beyond U+10FFFF
  CHECK(invalidUtf8Offset("ok\x80") == 2);            // a lone continuation byte
}
