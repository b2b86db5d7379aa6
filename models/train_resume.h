// The check a trainer makes before it builds anything for a --resume run, so that a run that
// cannot continue fails at once rather than after the data and models are loaded.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

namespace xmogen {

// What a run is, as a checkpoint records it (metadata "run/KEY"): the stage, the config and its
// contents, the data, the seed, the number of ranks. A --resume continues only the same run: the
// weights, the optimizer and the data order it restores belong to those, and a checkpoint of
// another dataset would carry that dataset's feature statistics into a bundle that records this
// one's.
using RunIdentity = std::map<std::string, std::string>;

// Refuses a --resume with no checkpoint in `run_dir`, one without its step, one past or short of
// `total_steps` (the cosine schedule is the run's: another --steps is another run), or one whose
// recorded identity differs from `identity` in any key, naming the file, the key and both values.
void checkResumeCheckpoint(const std::filesystem::path& run_dir, int total_steps,
                           const RunIdentity& identity);

// The same checks on a checkpoint's metadata (TrainLoop::loadCheckpoint makes them too).
void checkResumeMetadata(const std::map<std::string, std::string>& metadata, int total_steps,
                         const RunIdentity& identity, const std::string& where);

// A checkpoint's metadata entry `key` read whole as a non-negative integer, or as a finite
// number; throws naming `where` (the file), the key and what it holds when it is missing or not.
int64_t checkpointInteger(const std::map<std::string, std::string>& metadata,
                          const std::string& key, const std::string& where);
double checkpointNumber(const std::map<std::string, std::string>& metadata, const std::string& key,
                        const std::string& where);

}  // namespace xmogen
