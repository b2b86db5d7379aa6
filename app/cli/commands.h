// Every verb of the CLI, one file each (app/cli/<verb>_command.cpp). cli.cpp lists them.
#pragma once

#include <string>
#include <vector>

namespace xmogen::cli {

struct Command {
  const char* verb;     // "data"
  const char* subverb;  // "synth", or "" for a verb without subverbs
  const char* summary;  // one line for `xmogen --help`
  const char* usage;    // full help text printed by `--help` and on usage errors
  // Runs with the arguments after the (sub)verb. Returns the exit code; throws UsageError for
  // bad arguments and std::exception for runtime failures.
  int (*run)(const std::vector<std::string>& args);
};

extern const Command kDataSynthCommand;
extern const Command kDataStatsCommand;
extern const Command kDataImportCommand;
extern const Command kDataMergeCommand;
extern const Command kBenchSynthCommand;
extern const Command kSpeciesBuildCommand;
extern const Command kSpeciesConditionCommand;
extern const Command kExportCommand;
extern const Command kConvertCommand;
extern const Command kRenderCommand;
extern const Command kTposeCommand;
extern const Command kTrainCommand, kBenchTrainCommand;
extern const Command kGenerateCommand, kEditCommand, kTransitionCommand, kBenchGenerateCommand;
extern const Command kEvalCommand;

}  // namespace xmogen::cli
