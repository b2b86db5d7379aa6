#include "core/eval_table.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace xmogen {

namespace {

std::string cellText(const EvalCell& c, int decimals) {
  char buf[96];
  if (c.n > 1)
    std::snprintf(buf, sizeof buf, "%.*f±%.*f", decimals, c.mean, decimals, c.half_width);
  else
    std::snprintf(buf, sizeof buf, "%.*f", decimals, c.mean);
  return buf;
}

// Display width of UTF-8 text (the ± and arrows are one column each).
size_t displayWidth(const std::string& s) {
  size_t n = 0;
  for (unsigned char ch : s) n += (ch & 0xC0) != 0x80;
  return n;
}

std::string pad(const std::string& s, size_t width, bool right) {
  const size_t w = displayWidth(s);
  if (w >= width) return s;
  const std::string space(width - w, ' ');
  return right ? space + s : s + space;
}

}  // namespace

const EvalRow* EvalTable::row(const std::string& name) const {
  for (const EvalRow& r : rows)
    if (r.name == name) return &r;
  return nullptr;
}

std::string formatEvalTable(const EvalTable& table) {
  std::vector<std::string> headers{"Method"};
  for (const EvalColumn& c : table.columns)
    headers.push_back(c.header + (c.closer_to_real ? "→" : c.higher_is_better ? "↑" : "↓"));
  std::vector<std::vector<std::string>> lines;
  for (const EvalRow& r : table.rows) {
    std::vector<std::string> line{r.name};
    for (const EvalColumn& c : table.columns) {
      const auto it = r.cells.find(c.key);
      line.push_back(it == r.cells.end() ? "-" : cellText(it->second, c.decimals));
    }
    lines.push_back(line);
  }
  std::vector<size_t> width(headers.size());
  for (size_t i = 0; i < headers.size(); ++i) width[i] = displayWidth(headers[i]);
  for (const auto& line : lines)
    for (size_t i = 0; i < line.size(); ++i) width[i] = std::max(width[i], displayWidth(line[i]));

  std::ostringstream out;
  out << table.title << " (split " << table.split << ", " << table.items << " texts, "
      << table.repeats << (table.repeats == 1 ? " repeat" : " repeats") << ", mean±1.96σ/√n)\n";
  for (size_t i = 0; i < headers.size(); ++i)
    out << (i ? "  " : "") << pad(headers[i], width[i], i > 0);
  out << "\n";
  for (size_t r = 0; r < lines.size(); ++r) {
    for (size_t i = 0; i < lines[r].size(); ++i)
      out << (i ? "  " : "") << pad(lines[r][i], width[i], i > 0);
    if (!table.rows[r].note.empty()) out << "  (" << table.rows[r].note << ")";
    out << "\n";
  }
  return out.str();
}

nlohmann::json evalTableJson(const EvalTable& table) {
  nlohmann::json rows = nlohmann::json::array();
  for (const EvalRow& r : table.rows) {
    nlohmann::json cells = nlohmann::json::object();
    for (const auto& [key, c] : r.cells)
      cells[key] = {{"mean", c.mean}, {"half_width", c.half_width}, {"n", c.n}};
    nlohmann::json row = {{"name", r.name}, {"metrics", cells}};
    if (!r.note.empty()) row["note"] = r.note;
    rows.push_back(row);
  }
  nlohmann::json columns = nlohmann::json::array();
  for (const EvalColumn& c : table.columns)
    columns.push_back({{"key", c.key}, {"header", c.header}});
  return {{"title", table.title},     {"split", table.split},     {"items", table.items},
          {"repeats", table.repeats}, {"skipped", table.skipped}, {"seconds", table.seconds},
          {"info", table.info},       {"columns", columns},       {"rows", rows}};
}

}  // namespace xmogen
