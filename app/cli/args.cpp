#include "app/cli/args.h"

#include <optional>
#include <sstream>

#include "core/number_text.h"

namespace xmogen::cli {

Args::Args(const std::vector<std::string>& argv, const std::set<std::string>& value_options,
           const std::set<std::string>& flag_options) {
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a == "--help" || a == "-h") {
      help_ = true;
    } else if (a.rfind("--", 0) == 0 && a.size() > 2) {
      std::string name = a.substr(2), value;
      const size_t eq = name.find('=');
      const bool inline_value = eq != std::string::npos;
      if (inline_value) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
      }
      if (value_options.count(name)) {
        if (!inline_value) {
          if (i + 1 >= argv.size()) throw UsageError("option --" + name + " needs a value");
          value = argv[++i];
        }
        values_[name].push_back(value);
      } else if (flag_options.count(name)) {
        if (inline_value) throw UsageError("option --" + name + " takes no value");
        flags_.insert(name);
      } else {
        throw UsageError("unknown option --" + name);
      }
    } else {
      positionals_.push_back(a);
    }
  }
}

bool Args::has(const std::string& option) const {
  return values_.count(option) > 0 || flags_.count(option) > 0;
}

std::string Args::get(const std::string& option) const {
  auto it = values_.find(option);
  if (it == values_.end()) throw UsageError("missing required option --" + option);
  return it->second.back();
}

std::string Args::get(const std::string& option, const std::string& fallback) const {
  auto it = values_.find(option);
  return it == values_.end() ? fallback : it->second.back();
}

std::vector<std::string> Args::getAll(const std::string& option) const {
  std::vector<std::string> out;
  auto it = values_.find(option);
  if (it == values_.end()) return out;
  for (const std::string& v : it->second) {
    std::stringstream ss(v);
    std::string item;
    while (std::getline(ss, item, ','))
      if (!item.empty()) out.push_back(item);
  }
  return out;
}

long Args::getInt(const std::string& option, long fallback, long min_value, long max_value) const {
  if (!values_.count(option)) return fallback;
  const std::string s = get(option);
  const std::optional<long long> v = parseWholeNumber(s);
  if (!v) throw UsageError("--" + option + " expects an integer, got '" + s + "'");
  if (*v < min_value || *v > max_value)
    throw UsageError("--" + option + " must be between " + std::to_string(min_value) + " and " +
                     std::to_string(max_value) + ", got " + s);
  return static_cast<long>(*v);
}

double Args::getDouble(const std::string& option, double fallback) const {
  if (!values_.count(option)) return fallback;
  const std::string s = get(option);
  const std::optional<double> v = parseFiniteNumber(s);
  if (!v) throw UsageError("--" + option + " expects a finite number, got '" + s + "'");
  return *v;
}

}  // namespace xmogen::cli
