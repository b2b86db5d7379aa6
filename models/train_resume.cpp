#include "models/train_resume.h"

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
  const auto it = file.metadata().find("step");
  if (it == file.metadata().end())
    throw std::runtime_error(checkpoint.string() + ": metadata 'step' is missing");
  if (std::stoi(it->second) > total_steps)
    throw std::runtime_error(checkpoint.string() + ": checkpoint at step " + it->second +
                             " is past this run's " + std::to_string(total_steps) +
                             " steps (give --steps of at least that)");
}

}  // namespace xmogen
