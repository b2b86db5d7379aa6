#include "models/train_resume.h"

#include <optional>
#include <stdexcept>
#include <string>

#include "core/number_text.h"
#include "core/safetensors.h"

namespace xmogen {

void checkResumeCheckpoint(const std::filesystem::path& run_dir, int total_steps,
                           const RunIdentity& identity) {
  const std::filesystem::path checkpoint = run_dir / "checkpoint.safetensors";
  if (!std::filesystem::exists(checkpoint))
    throw std::runtime_error(checkpoint.string() +
                             ": no checkpoint to resume from (run without --resume)");
  const SafetensorsFile file = SafetensorsFile::read(checkpoint);
  checkResumeMetadata(file.metadata(), total_steps, identity, checkpoint.string());
}

void checkResumeMetadata(const std::map<std::string, std::string>& metadata, int total_steps,
                         const RunIdentity& identity, const std::string& where) {
  const int64_t step = checkpointInteger(metadata, "step", where);
  const int64_t written_for = checkpointInteger(metadata, "total_steps", where);
  if (written_for != total_steps)
    throw std::runtime_error(where + ": the checkpoint is of a run of " +
                             std::to_string(written_for) + " steps, this one has " +
                             std::to_string(total_steps) + " (resume with --steps " +
                             std::to_string(written_for) + ", or start again without --resume)");
  if (step > total_steps)  // a damaged checkpoint: its own run was shorter than its step
    throw std::runtime_error(where + ": checkpoint at step " + std::to_string(step) +
                             " is past its run's " + std::to_string(total_steps) + " steps");
  for (const auto& [key, value] : identity) {
    const auto it = metadata.find("run/" + key);
    if (it == metadata.end())
      throw std::runtime_error(where + ": the checkpoint does not record its run's " + key +
                               " (an older xmogen wrote it): start again without --resume");
    if (it->second != value)
      throw std::runtime_error(where + ": the checkpoint's run had " + key + " '" + it->second +
                               "', this one has '" + value +
                               "' (resume with the same, or start again without --resume)");
  }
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
  const std::optional<long long> v = parseWholeNumber(s);
  if (!v || *v < 0)
    throw std::runtime_error(where + ": metadata '" + key + "' is '" + s +
                             "', expected a whole number >= 0");
  return *v;
}

double checkpointNumber(const std::map<std::string, std::string>& metadata, const std::string& key,
                        const std::string& where) {
  const std::string& s = entry(metadata, key, where);
  const std::optional<double> v = parseFiniteNumber(s);
  if (!v)
    throw std::runtime_error(where + ": metadata '" + key + "' is '" + s +
                             "', expected a finite number");
  return *v;
}

}  // namespace xmogen
