// Minimal option parser for the CLI verbs: `--name value`, `--flag`, and positionals. Unknown
// options and missing values are usage errors (exit code 2) that name the option.
#pragma once

#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace xmogen::cli {

// Thrown for anything the user typed wrong; main prints it with the verb's usage and exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  // `value_options` take a value, `flag_options` do not; anything else starting with "--" is an
  // error. "--help" / "-h" is always accepted and sets help().
  Args(const std::vector<std::string>& argv, const std::set<std::string>& value_options,
       const std::set<std::string>& flag_options);

  bool help() const { return help_; }
  bool has(const std::string& option) const;
  std::string get(const std::string& option) const;  // throws UsageError when absent
  std::string get(const std::string& option, const std::string& fallback) const;
  std::vector<std::string> getAll(const std::string& option) const;  // repeated or comma-separated
  // Every value of a repeated option as given (file names: a comma is part of the name).
  std::vector<std::string> getRepeated(const std::string& option) const;
  long getInt(const std::string& option, long fallback, long min_value, long max_value) const;
  double getDouble(const std::string& option, double fallback) const;
  const std::vector<std::string>& positionals() const { return positionals_; }

 private:
  std::map<std::string, std::vector<std::string>> values_;
  std::set<std::string> flags_;
  std::vector<std::string> positionals_;
  bool help_ = false;
};

}  // namespace xmogen::cli
