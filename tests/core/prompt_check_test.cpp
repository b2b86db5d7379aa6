// Prompt validation (core/prompt_check.h): what generate/edit refuse, and what they pass on.
#include "core/prompt_check.h"

#include <catch2/catch.hpp>

using namespace xmogen;

TEST_CASE("prompt check: trims and accepts ordinary prompts", "[prompt]") {
  CHECK(checkPrompt("  a cat walks forward \n") == "a cat walks forward");
  CHECK(checkPrompt("a dog runs,\tthen\nsits") == "a dog runs,\tthen\nsits");
  CHECK(checkPrompt("un élan trotte — vite") == "un élan trotte — vite");  // multi-byte UTF-8
  CHECK(checkPrompt(std::string(1000, 'a')).size() == 1000);
  // The limit counts characters, not bytes: 1000 two-byte letters pass.
  std::string accents;
  for (int i = 0; i < 1000; ++i) accents += "é";
  CHECK(checkPrompt(accents) == accents);
}

TEST_CASE("prompt check: refuses empty, long, malformed and control-character prompts",
          "[prompt]") {
  CHECK_THROWS_WITH(checkPrompt(""), Catch::Contains("empty or whitespace-only"));
  CHECK_THROWS_WITH(checkPrompt(" \t\n "), Catch::Contains("empty or whitespace-only"));
  // Unicode's spaces and invisible characters: no-break, ideographic, zero-width, a BOM.
  for (const char* blank : {"\xc2\xa0", "\xe3\x80\x80 ", "\xe2\x80\x8b\xe2\x80\x8b", "\xef\xbb\xbf",
                            " \xe2\x80\xaf\t"}) {
    INFO(blank);
    CHECK_THROWS_WITH(checkPrompt(blank), Catch::Contains("empty or whitespace-only"));
  }
  // One of them inside a real prompt is text like any other.
  CHECK(checkPrompt("a cat\xc2\xa0walks") == "a cat\xc2\xa0walks");
  CHECK_THROWS_WITH(checkPrompt(std::string(10000, 'a')),
                    Catch::Contains("10000 characters given, the limit is 1000"));
  CHECK_THROWS_WITH(checkPrompt(std::string(1001, 'a')), Catch::Contains("1001 characters"));
  CHECK_THROWS_WITH(checkPrompt("a cat\xff walks"),
                    Catch::Contains("invalid UTF-8 at byte offset 5"));
  CHECK_THROWS_WITH(checkPrompt("ab\xc3"), Catch::Contains("byte offset 2"));        // truncated
  CHECK_THROWS_WITH(checkPrompt("x\xc0\xaf"), Catch::Contains("byte offset 1"));     // overlong '/'
  CHECK_THROWS_WITH(checkPrompt("\xed\xa0\x80"), Catch::Contains("byte offset 0"));  // surrogate
  CHECK_THROWS_WITH(checkPrompt("run\x1b[0m"), Catch::Contains("U+001B at byte offset 3"));
  CHECK_THROWS_WITH(checkPrompt("a\rb"), Catch::Contains("U+000D"));
  CHECK_THROWS_WITH(checkPrompt(std::string("a\0b", 3)), Catch::Contains("U+0000"));
  CHECK_THROWS_WITH(checkPrompt("a\xc2\x85"
                                "b"),
                    Catch::Contains("U+0085"));  // C1 control
  CHECK_THROWS_AS(checkPrompt(""), std::invalid_argument);
}
