// xmogen bench train: training samples per second of one stage (or every stage).
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "models/stage_training.h"

namespace xmogen::cli {

namespace {

constexpr char kUsage[] =
    "usage: xmogen bench train --config NAME --stage textenc|cgae|ae|mcm|gen|all [--data DIR]\n"
    "                          [--threads T] [--warmup W] [--window K] [--windows N]\n"
    "\n"
    "Runs the stage's real training step (batch, forward, backward, clipping, AdamW) and prints\n"
    "samples per second: the median over N timed windows of K steps after W warm-up steps.\n"
    "Upstream parts (the AE under mcm, ...) are randomly initialised: speed does not depend on\n"
    "what they learned. Without --data a small synthetic zoo is made in a temporary folder.\n"
    "\n"
    "  --config NAME   tiny, default or paper (default: default)\n"
    "  --stage STAGE   the stage to time, or all (default: all)\n"
    "  --data DIR      dataset folder (default: a 150-clip synthetic zoo)\n"
    "  --threads T     LibTorch threads (default: all cores but one)\n"
    "  --warmup W      untimed steps first (default 3)\n"
    "  --window K      steps per timed window (default 5)\n"
    "  --windows N     timed windows; the median is reported (default 5)\n";

int run(const std::vector<std::string>& argv) {
  const Args args(argv, {"config", "stage", "data", "threads", "warmup", "window", "windows"}, {});
  if (!args.positionals().empty())
    throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
  const std::string stage = args.get("stage", "all");
  std::vector<std::string> stages;
  if (stage == "all") {
    stages = trainStages();
  } else {
    for (const std::string& s : trainStages())
      if (s == stage) stages = {s};
    if (stages.empty())
      throw UsageError("unknown stage '" + stage +
                       "' (expected textenc, cgae, ae, mcm, gen or all)");
  }
  StageBenchOptions o;
  o.config = args.get("config", "default");
  o.data = args.get("data", "");
  o.threads = static_cast<int>(args.getInt("threads", 0, 1, 1024));
  o.warmup_steps = static_cast<int>(args.getInt("warmup", 3, 0, 100000));
  o.window_steps = static_cast<int>(args.getInt("window", 5, 1, 100000));
  o.windows = static_cast<int>(args.getInt("windows", 5, 1, 1000));
#ifdef XMOGEN_HAVE_TORCH
  for (const std::string& s : stages) {
    o.stage = s;
    const StageBenchResult r = benchStage(o);
    std::string windows;
    char buf[32];
    for (double w : r.window_rates) {
      std::snprintf(buf, sizeof buf, "%s%.1f", windows.empty() ? "" : " ", w);
      windows += buf;
    }
    std::printf(
        "bench train %s (config %s, %d threads): %.1f samples/s, median of %d windows of %d "
        "steps x %d samples [%s]\n",
        s.c_str(), o.config.c_str(), r.threads, r.samples_per_s, o.windows, o.window_steps, r.batch,
        windows.c_str());
    std::fflush(stdout);
  }
  return 0;
#else
  throw std::runtime_error("this xmogen was built without LibTorch (install libtorch-dev)");
#endif
}

}  // namespace

const Command kBenchTrainCommand{"bench", "train", "benchmark training samples/s per stage", kUsage,
                                 run};

}  // namespace xmogen::cli
