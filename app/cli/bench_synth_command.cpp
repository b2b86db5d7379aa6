// xmogen bench synth: how fast the procedural zoo makes clips, on one core.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "core/median.h"
#include "core/species_table.h"
#include "core/zoo.h"

namespace xmogen::cli {

namespace {

constexpr char kUsage[] =
    "usage: xmogen bench synth [--clips N] [--repeats R] [--seed S]\n"
    "\n"
    "Synthesises N clips (motion + captions, species cycling through the table) R times on one\n"
    "thread, in memory, and prints the median clips per second and per minute and the median\n"
    "milliseconds per clip. Target: 2,000 clips a minute on one core.\n"
    "\n"
    "  --clips N     clips per repeat (default 200)\n"
    "  --repeats R   repeats; the median is reported (default 5)\n"
    "  --seed S      seed (default 0)\n";

int run(const std::vector<std::string>& argv) {
  const Args args(argv, {"clips", "repeats", "seed"}, {});
  if (!args.positionals().empty())
    throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
  const int clips = static_cast<int>(args.getInt("clips", 200, 1, 1000000));
  const int repeats = static_cast<int>(args.getInt("repeats", 5, 1, 1000));
  const uint64_t seed = static_cast<uint64_t>(args.getInt("seed", 0, 0, 1L << 62));
  const auto& species = builtinSpecies().all();
  std::vector<double> rates;
  long frames = 0;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < clips; ++i) {
      const ZooClip c = makeZooClip(species[i % species.size()], seed + r, i);
      frames += c.motion.frames;
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rates.push_back(clips / s);
    std::printf("repeat %d: %d clips in %.3f s (%.0f clips/s)\n", r + 1, clips, s, clips / s);
  }
  const double m = median(rates);
  std::printf(
      "bench synth: median %.0f clips/s = %.0f clips/min on one core, %.2f ms/clip, "
      "mean clip %.1f s (target 2000 clips/min)\n",
      m, 60 * m, 1000 / m, frames / double(repeats * clips) / kFps);
  return 0;
}

}  // namespace

const Command kBenchSynthCommand{"bench", "synth", "benchmark procedural-zoo synthesis", kUsage,
                                 run};

}  // namespace xmogen::cli
