// ConfigSection: a config file's section is read typed and in range, and every refusal names the
// file, the section and the field.
#include "core/config_section.h"

#include <catch2/catch.hpp>
#include <stdexcept>

using Catch::Contains;
using nlohmann::json;
using xmogen::ConfigSection;

namespace {

// The message of the error that reading section "ae" of `doc` with `read` throws, or "".
template <typename Read>
std::string refusal(const json& doc, Read read) {
  try {
    ConfigSection s(doc, "ae", "f.json");
    read(s);
    s.finish();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("a config section reads its fields and keeps the defaults of those it lacks",
          "[config_section]") {
  const json doc = {{"ae", {{"width", 192}, {"foot_weight", 0.05}, {"bottleneck", "vq"}}}};
  int width = 1, layers = 3;
  double foot = 0, lr = 4e-4;
  std::string bottleneck = "none";
  bool words = true;
  ConfigSection s(doc, "ae", "f.json");
  s.positive("width", &width).positive("layers", &layers);
  s.nonNegative("foot_weight", &foot).positiveAtMost("lr", &lr, 1);
  s.oneOf("bottleneck", &bottleneck, {"none", "vq"}).boolean("use_words", &words);
  s.finish();
  CHECK(width == 192);
  CHECK(layers == 3);
  CHECK(foot == 0.05);
  CHECK(lr == 4e-4);
  CHECK(bottleneck == "vq");
  CHECK(words);
  CHECK(s.where() == "f.json: ae");

  // A file without the section leaves everything as it was.
  ConfigSection none(json::object(), "ae", "f.json");
  none.positive("width", &width);
  none.finish();
  CHECK(width == 192);
}

TEST_CASE("a config section refuses unknown, mistyped and out-of-range fields by name",
          "[config_section]") {
  int i = 0;
  double d = 0;
  std::string str;
  bool b = false;
  CHECK_THAT(refusal({{"ae", {{"widht", 3}}}}, [&](ConfigSection& s) { s.positive("width", &i); }),
             Contains("f.json: ae.widht: unknown field"));
  CHECK_THAT(refusal({{"ae", 3}}, [](ConfigSection&) {}),
             Contains("f.json: ae: expected an object"));
  for (const json& bad : {json(0), json(-2), json(2.5), json("8"), json(3000000000L)})
    CHECK_THAT(
        refusal({{"ae", {{"width", bad}}}}, [&](ConfigSection& s) { s.positive("width", &i); }),
        Contains("f.json: ae.width: expected a positive integer"));
  CHECK_THAT(
      refusal({{"ae", {{"drop", 1.0}}}}, [&](ConfigSection& s) { s.nonNegative("drop", &d, 1); }),
      Contains("ae.drop: expected a finite number >= 0 and < 1"));
  CHECK_THAT(
      refusal({{"ae", {{"drop", -0.1}}}}, [&](ConfigSection& s) { s.nonNegative("drop", &d); }),
      Contains("ae.drop: expected a finite number >= 0"));
  CHECK_THAT(
      refusal({{"ae", {{"t", 0.0}}}}, [&](ConfigSection& s) { s.positiveAtMost("t", &d, 1); }),
      Contains("ae.t: expected a finite number > 0"));
  CHECK(refusal({{"ae", {{"t", 1.0}}}}, [&](ConfigSection& s) {
          s.positiveAtMost("t", &d, 1);
        }).empty());
  CHECK_THAT(refusal({{"ae", {{"mode", "adam"}}}},
                     [&](ConfigSection& s) {
                       s.oneOf("mode", &str, {"cross", "adaln"});
                     }),
             Contains("ae.mode: expected one of adaln, cross"));
  CHECK_THAT(refusal({{"ae", {{"on", 1}}}}, [&](ConfigSection& s) { s.boolean("on", &b); }),
             Contains("ae.on: expected true or false"));
  CHECK_THAT(refusal({{"ae", json::object()}},
                     [&](ConfigSection& s) { s.divisible("width", 100, "heads", 3); }),
             Contains("f.json: ae: width (100) must be divisible by heads (3)"));
}
