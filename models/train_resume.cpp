#include "models/train_resume.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "core/safetensors.h"

namespace xmogen {

void checkResumeCheckpoint(const std::filesystem::path& run_dir, int total_steps) {
  const std::filesystem::path checkpoint = run_dir / "checkpoint.safetensors";
  if (!std::filesystem::exists(checkpoint))
    throw std::runtime_error(checkpoint.string() +
                             ": no checkpoint to resume from (run without --resume)");
  const SafetensorsFile file = SafetensorsFile::read(checkpoint);
  const int64_t step = checkpointInteger(file.metadata(), "step", checkpoint.string());
  if (step > total_steps)
    throw std::runtime_error(checkpoint.string() + ": checkpoint at step " + std::to_string(step) +
                             " is past this run's " + std::to_string(total_steps) +
                             " steps (give --steps of at least that)");
}

namespace {

const std::string& entry(const std::map<std::string, std::string>& metadata, const std::string& key,
                         const std::string& where) {
  const auto it = metadata.find(key);
  if (it == metadata.end()) throw std::runtime_error(where + ": metadata '" + key + "' is missing");
  return it->second;
}

}  // namespace

int64_t checkpointInteger(const std::map<std::string, std::string>& metadata,
                          const std::string& key, const std::string& where) {
  const std::string& s = entry(metadata, key, where);
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || errno == ERANGE || v < 0)
    throw std::runtime_error(where + ": metadata '" + key + "' is '" + s +
                             "', expected a whole number >= 0");
  return v;
}

double checkpointNumber(const std::map<std::string, std::string>& metadata, const std::string& key,
                        const std::string& where) {
  const std::string& s = entry(metadata, key, where);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v))
    throw std::runtime_error(where + ": metadata '" + key + "' is '" + s +
                             "', expected a finite number");
  return v;
}

}  // namespace xmogen
