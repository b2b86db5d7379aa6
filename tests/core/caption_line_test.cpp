// One line of a dataset's texts/ID.txt: caption#start_sec#end_sec (HumanML3D's layout).
#include <catch2/catch.hpp>

#include "core/dataset.h"

using namespace xmogen;

namespace {

std::string refusal(const std::string& line) {
  try {
    parseCaptionLine(line, "texts/a.txt:1");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("caption lines: times are read, a '#' inside the caption is kept", "[dataset]") {
  const Caption c = parseCaptionLine("a dog runs #fast#1.5#3", "w");
  CHECK(c.text == "a dog runs #fast");
  CHECK(c.start_s == 1.5);
  CHECK(c.end_s == 3);
  CHECK(parseCaptionLine(formatCaptionLine(c), "w").text == c.text);
}

TEST_CASE("caption lines: times that are not finite seconds in order are refused", "[dataset]") {
  // stod reads nan and inf; a NaN start compared false against every bound and was accepted.
  for (const char* line : {"walks#nan#1", "walks#0#nan", "walks#inf#inf", "walks#0#-inf"}) {
    INFO(line);
    CHECK_THAT(refusal(line),
               Catch::Contains("texts/a.txt:1") && Catch::Contains("finite numbers in seconds"));
  }
  CHECK_THAT(refusal("walks#2#1"), Catch::Contains("start_sec <= end_sec"));
  CHECK_THAT(refusal("walks#x#1"), Catch::Contains("finite numbers in seconds"));
}
