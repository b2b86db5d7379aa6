#include "core/config_section.h"

#include <stdexcept>

namespace xmogen {

using nlohmann::json;

ConfigSection::ConfigSection(const json& doc, const std::string& name, const std::string& file)
    : where_(file + ": " + name) {
  if (!doc.contains(name)) return;
  j_ = &doc.at(name);
  if (!j_->is_object()) throw std::runtime_error(where_ + ": expected an object");
}

const json* ConfigSection::get(const char* key) {
  used_.insert(key);
  return j_ && j_->contains(key) ? &j_->at(key) : nullptr;
}

ConfigSection& ConfigSection::positive(const char* key, int* out) {
  if (const json* v = get(key)) {
    if (!v->is_number_integer() || v->get<long>() <= 0 || v->get<long>() > 1000000000)
      throw std::runtime_error(where_ + "." + key + ": expected a positive integer");
    *out = v->get<int>();
  }
  return *this;
}

ConfigSection& ConfigSection::positiveAtMost(const char* key, double* out, double max) {
  if (const json* v = get(key)) {
    if (!v->is_number() || !std::isfinite(v->get<double>()) || v->get<double>() <= 0 ||
        v->get<double>() > max)
      throw std::runtime_error(where_ + "." + key +
                               ": expected a finite number > 0 and <= " + std::to_string(max));
    *out = v->get<double>();
  }
  return *this;
}

ConfigSection& ConfigSection::nonNegative(const char* key, double* out, double max_exclusive) {
  if (const json* v = get(key)) {
    if (!v->is_number() || !std::isfinite(v->get<double>()) || v->get<double>() < 0 ||
        v->get<double>() >= max_exclusive)
      throw std::runtime_error(where_ + "." + key + ": expected a finite number >= 0" +
                               (std::isfinite(max_exclusive)
                                    ? " and < " + std::to_string(max_exclusive)
                                    : std::string()));
    *out = v->get<double>();
  }
  return *this;
}

ConfigSection& ConfigSection::oneOf(const char* key, std::string* out,
                                    const std::set<std::string>& allowed) {
  if (const json* v = get(key)) {
    if (!v->is_string() || !allowed.count(v->get<std::string>())) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw std::runtime_error(where_ + "." + key + ": expected one of " + list);
    }
    *out = v->get<std::string>();
  }
  return *this;
}

ConfigSection& ConfigSection::boolean(const char* key, bool* out) {
  if (const json* v = get(key)) {
    if (!v->is_boolean()) throw std::runtime_error(where_ + "." + key + ": expected true or false");
    *out = v->get<bool>();
  }
  return *this;
}

void ConfigSection::divisible(const char* width_key, int width, const char* heads_key,
                              int heads) const {
  if (width % heads != 0)
    throw std::runtime_error(where_ + ": " + width_key + " (" + std::to_string(width) +
                             ") must be divisible by " + heads_key + " (" + std::to_string(heads) +
                             ")");
}

void ConfigSection::finish() const {
  if (!j_) return;
  for (const auto& [key, value] : j_->items())
    if (!used_.count(key)) throw std::runtime_error(where_ + "." + key + ": unknown field");
}

}  // namespace xmogen
