// A table of evaluation results in the paper's layout (DESIGN §5) and its text and JSON forms.
// Rows are methods (Real, the model, variants), columns metrics; every cell is a mean over repeats
// with its 95% half-width (1.96 sigma / sqrt(n)). No LibTorch: `xmogen eval` fills it, tests read
// it.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace xmogen {

struct EvalCell {
  double mean = 0, half_width = 0;
  int n = 0;  // repeats
};

struct EvalColumn {
  std::string key;     // "top1", "fid", ... (the JSON name)
  std::string header;  // "Top-1", "FID", ...
  int decimals = 3;
  bool higher_is_better = false;  // for the arrow in the header
  bool closer_to_real = false;    // Diversity, skating: the Real row is the target
};

struct EvalRow {
  std::string name;
  std::map<std::string, EvalCell> cells;  // by column key; a missing key prints as "-"
  std::string note;                       // e.g. "not trained: xmogen train ..." (no cells)
};

struct EvalTable {
  std::string title;
  std::string split;
  std::vector<EvalColumn> columns;
  std::vector<EvalRow> rows;
  int items = 0;  // test texts per repeat
  int repeats = 0;
  int skipped = 0;  // clips with no caption long enough
  double seconds = 0;
  std::map<std::string, std::string> info;  // model, evaluator, data, settings

  const EvalRow* row(const std::string& name) const;
};

// Aligned text: a header with the arrows (up = higher is better, down = lower, -> = closer to
// Real), one line per row with "mean±half" cells, notes after the row name.
std::string formatEvalTable(const EvalTable& table);
nlohmann::json evalTableJson(const EvalTable& table);

}  // namespace xmogen
