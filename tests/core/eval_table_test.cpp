#include "core/eval_table.h"

#include <catch2/catch.hpp>

using namespace xmogen;

TEST_CASE("eval table: aligned text with arrows and intervals, JSON with every cell", "[eval]") {
  EvalTable t;
  t.title = "Generation";
  t.split = "test";
  t.items = 256;
  t.repeats = 3;
  t.columns = {{"top1", "Top-1", 3, true, false},
               {"fid", "FID", 2, false, false},
               {"diversity", "Diversity", 3, false, true}};
  t.rows.push_back({"Real", {{"top1", {0.5111, 0.0042, 3}}, {"fid", {0.0021, 0.0004, 3}}}, ""});
  t.rows.push_back({"no_words", {}, "not trained"});
  const std::string text = formatEvalTable(t);
  CHECK(text.find("Generation (split test, 256 texts, 3 repeats") != std::string::npos);
  CHECK(text.find("Top-1↑") != std::string::npos);
  CHECK(text.find("FID↓") != std::string::npos);
  CHECK(text.find("Diversity→") != std::string::npos);
  CHECK(text.find("0.511±0.004") != std::string::npos);
  CHECK(text.find("0.00±0.00") != std::string::npos);
  CHECK(text.find("(not trained)") != std::string::npos);
  // Columns line up: the header and the Real row have the same display width.
  const auto width = [](const std::string& line) {
    size_t n = 0;
    for (unsigned char ch : line) n += (ch & 0xC0) != 0x80;
    return n;
  };
  const size_t h = text.find('\n') + 1;
  const std::string header = text.substr(h, text.find('\n', h) - h);
  const size_t r = text.find("Real");
  const std::string real = text.substr(r, text.find('\n', r) - r);
  CHECK(width(header) == width(real));
  const nlohmann::json j = evalTableJson(t);
  CHECK(j["rows"][0]["metrics"]["top1"]["mean"].get<double>() == Approx(0.5111));
  CHECK(j["rows"][0]["metrics"]["top1"]["n"].get<int>() == 3);
  CHECK(j["rows"][1]["note"] == "not trained");
  CHECK(j["repeats"] == 3);
  REQUIRE(t.row("Real"));
  CHECK(t.row("nothing") == nullptr);
}
