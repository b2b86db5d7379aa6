// Whole-string number parsing for options and file fields.
#include "core/number_text.h"

#include <catch2/catch.hpp>

using namespace xmogen;

TEST_CASE("number text: the whole text is the number, in range and finite", "[number_text]") {
  CHECK(parseWholeNumber("42") == 42);
  CHECK(parseWholeNumber("-7") == -7);
  for (const char* bad : {"", " ", "2a", "4.5", "99999999999999999999", "x"}) {
    INFO(bad);
    CHECK_FALSE(parseWholeNumber(bad));
  }
  CHECK(parseFiniteNumber("1.5") == 1.5);
  CHECK(parseFiniteNumber("-2e3") == -2000);
  for (const char* bad : {"", "nan", "inf", "-inf", "1e999", "1.5s", "x"}) {
    INFO(bad);
    CHECK_FALSE(parseFiniteNumber(bad));
  }
}
