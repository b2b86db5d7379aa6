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

namespace {

// An option read as one value must be given once: `export --out a.glb --out b.bvh` wrote only
// b.bvh, and `--seed 1 --seed 2` would be one of them silently.
const std::string& single(const std::string& option, const std::vector<std::string>& values) {
  if (values.size() > 1)
    throw UsageError("--" + option + " is given " + std::to_string(values.size()) +
                     " times; expected once");
  return values.back();
}

}  // namespace

std::string Args::get(const std::string& option) const {
  auto it = values_.find(option);
  if (it == values_.end()) throw UsageError("missing required option --" + option);
  return single(option, it->second);
}

std::string Args::get(const std::string& option, const std::string& fallback) const {
  auto it = values_.find(option);
  return it == values_.end() ? fallback : single(option, it->second);
}

std::vector<std::string> Args::getRepeated(const std::string& option) const {
  auto it = values_.find(option);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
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
