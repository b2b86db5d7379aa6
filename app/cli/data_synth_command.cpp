// xmogen data synth: write a procedural-zoo dataset.
#include <iostream>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/progress_bar.h"
#include "core/motion_clip.h"
#include "core/species_table.h"
#include "core/zoo_dataset.h"

namespace xmogen::cli {

namespace {

constexpr char kUsage[] =
    "usage: xmogen data synth --out DIR [--clips N] [--seed S] [--species ID,...]\n"
    "                         [--unseen ID,...] [--biped-share F] [--jobs N] [--force]\n"
    "\n"
    "Synthesises a procedural-zoo dataset (joints/, texts/, meta.jsonl, species.json, splits/,\n"
    "stats/) in DIR. The same seed writes byte-identical files whatever --jobs is. The dataset\n"
    "is built in DIR.partial-PID and renamed to DIR at the end.\n"
    "\n"
    "  --out DIR          dataset folder to create\n"
    "  --clips N          number of clips (default 1000)\n"
    "  --seed S           random seed (default 0)\n"
    "  --species IDS      comma-separated species ids (default: every species in the table)\n"
    "  --unseen IDS       species held out as test_unseen (default: okapi, eurasian_lynx,\n"
    "                     golden_jackal, reindeer, american_black_bear, where chosen)\n"
    "  --biped-share F    share of clips given to human builds (default 0.3)\n"
    "  --jobs N           worker threads (default: all cores)\n"
    "  --force            replace DIR if it exists\n";

int run(const std::vector<std::string>& argv) {
  const Args args(argv, {"out", "clips", "seed", "species", "unseen", "biped-share", "jobs"},
                  {"force"});
  if (!args.positionals().empty())
    throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
  ZooDatasetOptions opt;
  opt.out = args.get("out");
  opt.clips = static_cast<int>(args.getInt("clips", 1000, 1, 10000000));
  opt.seed = static_cast<uint64_t>(args.getInt("seed", 0, 0, 1L << 62));
  opt.species = args.getAll("species");
  opt.unseen = args.getAll("unseen");
  opt.biped_share = args.getDouble("biped-share", 0.3);
  if (opt.biped_share < 0 || opt.biped_share > 1)
    throw UsageError("--biped-share must be in [0, 1]");
  opt.jobs = static_cast<int>(args.getInt("jobs", 0, 0, 256));
  opt.force = args.has("force");
  ProgressBar bar("synth", opt.clips);
  opt.progress = [&bar](int done, int) { bar.update(done); };
  const ZooDatasetSummary s = writeZooDataset(opt, builtinSpecies());
  bar.finish();
  std::cout << "wrote " << opt.out.string() << ": " << s.clips << " clips, " << s.frames
            << " frames (" << s.frames / double(kFps) / 3600.0 << " h) in " << s.seconds << " s\n"
            << "splits: train " << s.split_sizes[0] << ", val " << s.split_sizes[1] << ", test "
            << s.split_sizes[2] << ", test_unseen " << s.split_sizes[3] << " (held out:";
  for (const std::string& u : s.unseen) std::cout << " " << u;
  std::cout << (s.unseen.empty() ? " none)\n" : ")\n");
  return 0;
}

}  // namespace

const Command kDataSynthCommand{"data", "synth", "synthesise a procedural-zoo dataset", kUsage,
                                run};

}  // namespace xmogen::cli
