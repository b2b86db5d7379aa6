// One section of a JSON config file ("ae", "train", ...) read field by field. Fields are optional
// (the struct read into holds the defaults) but must be typed and in range, and a key no reader
// asked for is a typo that finish() refuses. Every error names the file, the section and the field
// ("default.json: ae.width: expected a positive integer").
#pragma once

#include <cmath>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

namespace xmogen {

class ConfigSection {
 public:
  // `doc` is the whole file; a missing section leaves every field at its default.
  ConfigSection(const nlohmann::json& doc, const std::string& name, const std::string& file);

  // An integer from 1 to 1e9 (a larger one would not fit the int it is read into).
  ConfigSection& positive(const char* key, int* out);
  // A finite number above 0 and at most `max`.
  ConfigSection& positiveAtMost(const char* key, double* out, double max);
  // A finite number from 0 (included) to `max_exclusive` (excluded).
  ConfigSection& nonNegative(const char* key, double* out, double max_exclusive = INFINITY);
  ConfigSection& oneOf(const char* key, std::string* out, const std::set<std::string>& allowed);
  ConfigSection& boolean(const char* key, bool* out);

  // Refuses a width that `heads` attention heads cannot split evenly, naming both fields.
  void divisible(const char* width_key, int width, const char* heads_key, int heads) const;
  // Refuses the first key of the section that no reader above asked for.
  void finish() const;
  // "FILE: SECTION", the prefix of this section's errors.
  const std::string& where() const { return where_; }

 private:
  const nlohmann::json* get(const char* key);

  std::string where_;
  const nlohmann::json* j_ = nullptr;
  std::set<std::string> used_;
};

}  // namespace xmogen
