#include "core/csv_reader.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/utf8_text.h"

namespace xmogen {

namespace {

// Splits the whole text into records; newlines inside quotes belong to the field.
std::vector<std::pair<int, std::vector<std::string>>> parseRecords(const std::string& text,
                                                                   const std::string& where) {
  std::vector<std::pair<int, std::vector<std::string>>> records;
  std::vector<std::string> fields;
  std::string field;
  bool in_quotes = false, any = false;
  int line = 1, record_line = 1;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_quotes) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          in_quotes = false;
        }
      } else {
        if (c == '\n') ++line;
        field += c;
      }
      continue;
    }
    if (c == '"') {
      in_quotes = true;
      any = true;
    } else if (c == ',') {
      fields.push_back(field);
      field.clear();
      any = true;
    } else if (c == '\r') {
      // CRLF: the \n that follows ends the record.
    } else if (c == '\n') {
      if (any || !field.empty()) {
        fields.push_back(field);
        records.push_back({record_line, fields});
      }
      fields.clear();
      field.clear();
      any = false;
      record_line = ++line;
    } else {
      field += c;
      any = true;
    }
  }
  if (in_quotes)
    throw std::runtime_error(where + ": unterminated quoted field starting on line " +
                             std::to_string(record_line));
  if (any || !field.empty()) {
    fields.push_back(field);
    records.push_back({record_line, fields});
  }
  return records;
}

}  // namespace

CsvTable readCsv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  dropUtf8Bom(&text);  // else the first header name starts with it
  auto records = parseRecords(text, path.string());
  if (records.empty()) throw std::runtime_error(path.string() + ": empty file, expected a header");
  CsvTable table;
  table.header = records[0].second;
  for (size_t r = 1; r < records.size(); ++r) {
    const auto& [line, fields] = records[r];
    if (fields.size() != table.header.size())
      throw std::runtime_error(path.string() + ":" + std::to_string(line) + ": " +
                               std::to_string(fields.size()) + " fields, expected " +
                               std::to_string(table.header.size()) + " as in the header");
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < fields.size(); ++i) row[table.header[i]] = fields[i];
    table.rows.push_back(std::move(row));
    table.line_numbers.push_back(line);
  }
  return table;
}

}  // namespace xmogen
