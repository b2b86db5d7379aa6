// The check a trainer makes before it builds anything for a --resume run, so that a run that
// cannot continue fails at once rather than after the data and models are loaded.
#pragma once

#include <filesystem>

namespace xmogen {

// Refuses a --resume with no checkpoint in `run_dir`, one without its step, or one past
// `total_steps` (a shorter --steps than the run it continues), naming the file.
void checkResumeCheckpoint(const std::filesystem::path& run_dir, int total_steps);

}  // namespace xmogen
