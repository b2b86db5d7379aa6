// xmogen data merge: several dataset folders into one with a species-level held-out split.
#include <iostream>
#include <memory>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/progress_bar.h"
#include "core/dataset_merge.h"

namespace xmogen::cli {

namespace {

constexpr char kUsage[] =
    "usage: xmogen data merge DIR... --out DIR --unseen K [--seed S] [--force]\n"
    "\n"
    "Combines datasets into one (clip ids become FOLDER_ID, FOLDER being each source folder's\n"
    "name; species tables merged, the first dataset's bone lengths kept with a warning when\n"
    "they differ; the same species id must have the same body plan). K species with clips,\n"
    "chosen by the seed among the non-human ones, go wholly to test_unseen; every other clip\n"
    "keeps its train/val/test split. stats/ are computed afresh from the merged train split.\n"
    "\n"
    "  --out DIR          dataset folder to create\n"
    "  --unseen K         number of species held out as test_unseen (0 = none)\n"
    "  --seed S           chooses the held-out species (default 0)\n"
    "  --force            replace DIR if it exists\n";

int run(const std::vector<std::string>& argv) {
  const Args args(argv, {"out", "unseen", "seed"}, {"force"});
  if (args.positionals().empty()) throw UsageError("missing the datasets to merge (DIR...)");
  DatasetMergeOptions opt;
  for (const std::string& p : args.positionals()) opt.inputs.emplace_back(p);
  opt.out = args.get("out");
  opt.unseen = static_cast<int>(args.getInt("unseen", -1, 0, 1000));
  if (!args.has("unseen")) throw UsageError("missing required option --unseen");
  opt.seed = static_cast<uint64_t>(args.getInt("seed", 0, 0, 1L << 62));
  opt.force = args.has("force");
  std::unique_ptr<ProgressBar> bar;
  opt.progress = [&bar](int done, int total) {
    if (!bar) bar = std::make_unique<ProgressBar>("merge", total);
    bar->update(done);
  };
  const DatasetMergeSummary s = mergeDatasets(opt);
  if (bar) bar->finish();
  for (const std::string& w : s.warnings) std::cerr << "warning: " << w << "\n";
  std::cout << "wrote " << opt.out.string() << ": " << s.clips << " clips from "
            << opt.inputs.size() << " datasets, " << s.species.size() << " species\n"
            << "splits: train " << s.split_sizes[0] << ", val " << s.split_sizes[1] << ", test "
            << s.split_sizes[2] << ", test_unseen " << s.split_sizes[3] << " (held out:";
  for (const std::string& u : s.unseen) std::cout << " " << u;
  std::cout << (s.unseen.empty() ? " none)\n" : ")\n");
  return 0;
}

}  // namespace

// extern: commands.h (the lead wires verbs) may not declare it yet, and a const would be internal.
extern const Command kDataMergeCommand{
    "data", "merge", "merge datasets with a species-level held-out split", kUsage, run};

}  // namespace xmogen::cli
