// The check a trainer makes before it builds anything for a --resume run, so that a run that
// cannot continue fails at once rather than after the data and models are loaded.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

namespace xmogen {

// Refuses a --resume with no checkpoint in `run_dir`, one without its step, or one past
// `total_steps` (a shorter --steps than the run it continues), naming the file.
void checkResumeCheckpoint(const std::filesystem::path& run_dir, int total_steps);

// A checkpoint's metadata entry `key` read whole as a non-negative integer, or as a finite
// number; throws naming `where` (the file), the key and what it holds when it is missing or not.
int64_t checkpointInteger(const std::map<std::string, std::string>& metadata,
                          const std::string& key, const std::string& where);
double checkpointNumber(const std::map<std::string, std::string>& metadata, const std::string& key,
                        const std::string& where);

}  // namespace xmogen
