// RFC-4180 CSV reading (quoted fields, doubled quotes, CRLF) into rows of named fields.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace xmogen {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  std::vector<int> line_numbers;  // 1-based source line of each row, for error messages
};

// Throws std::runtime_error naming the file and line for unreadable files, unterminated quotes
// and rows whose field count differs from the header's.
CsvTable readCsv(const std::filesystem::path& path);

}  // namespace xmogen
