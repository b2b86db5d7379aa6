// xmogen data stats: what is in a dataset folder.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "core/dataset.h"

namespace xmogen::cli {

namespace {

constexpr char kUsage[] =
    "usage: xmogen data stats DIR\n"
    "\n"
    "Prints clip counts per split, species and action, a histogram of clip lengths, and the\n"
    "feature statistics (stats/mean.npy, stats/std.npy) of the dataset in DIR.\n";

void printHistogramRow(const std::string& label, int count, int max_count) {
  const int width = max_count > 0 ? 40 * count / max_count : 0;
  std::printf("  %-10s %6d %s\n", label.c_str(), count, std::string(width, '#').c_str());
}

int run(const std::vector<std::string>& argv) {
  const Args args(argv, {}, {});
  if (args.positionals().size() != 1) throw UsageError("expected one dataset folder");
  const Dataset d = Dataset::open(args.positionals()[0]);
  long frames = 0;
  std::map<std::string, int> per_species, per_action, per_plan;
  std::map<int, int> per_second;  // bucket k holds clips of [k, k+1) seconds (frames / fps)
  for (const ClipMeta& m : d.clips()) {
    frames += m.frames;
    ++per_species[m.species];
    for (const std::string& a : m.actions) ++per_action[a];
    const Species* s = d.species().find(m.species);
    ++per_plan[std::string(bodyPlanName(s->plan))];
    // The zoo's longest clips are exactly 10 s (200 or 201 frames): shown with the 9-10 s ones.
    const int whole_seconds = m.frames / kFps;
    ++per_second[whole_seconds == 10 && m.frames <= 10 * kFps + 1 ? 9 : whole_seconds];
  }
  std::printf("%s: %zu clips, %ld frames (%.2f h at %d fps), %zu species\n",
              d.dir().string().c_str(), d.clips().size(), frames, frames / double(kFps) / 3600.0,
              kFps, per_species.size());
  std::printf("splits:");
  for (const char* name : kSplitNames) std::printf(" %s %zu", name, d.split(name).size());
  std::printf("\nbody plans:");
  for (const auto& [plan, n] : per_plan) std::printf(" %s %d", plan.c_str(), n);
  std::printf("\n\nclips per species (* = held out in test_unseen):\n");
  const auto& unseen_ids = d.split("test_unseen");
  std::map<std::string, bool> unseen;
  for (const ClipMeta& m : d.clips())
    if (std::find(unseen_ids.begin(), unseen_ids.end(), m.id) != unseen_ids.end())
      unseen[m.species] = true;
  for (const auto& [species, n] : per_species)
    std::printf("  %-24s %6d%s\n", species.c_str(), n, unseen.count(species) ? " *" : "");
  if (!per_action.empty()) {
    std::printf("\nactions (%zu kinds; a clip chains 1-3):\n", per_action.size());
    std::vector<std::pair<int, std::string>> sorted;
    for (const auto& [a, n] : per_action) sorted.push_back({-n, a});
    std::sort(sorted.begin(), sorted.end());
    for (const auto& [neg, a] : sorted) std::printf("  %-16s %6d\n", a.c_str(), -neg);
  }
  std::printf("\nclip length:\n");
  int max_count = 0;
  for (const auto& [sec, n] : per_second) max_count = std::max(max_count, n);
  for (const auto& [sec, n] : per_second)
    printHistogramRow(std::to_string(sec) + "-" + std::to_string(sec + 1) + " s", n, max_count);
  const FeatureStats stats = d.readStats();
  static const char* const kGroupNames[4] = {
      "root yaw increment (rad/2)", "root x/z velocity (m/frame)", "root height (m)", "joints (m)"};
  std::printf("\nfeature statistics of the train split (stats/):\n");
  for (int g = 0; g < 4; ++g) {
    const auto [begin, end] = kFeatureGroups[g];
    double mean_lo = stats.mean[begin], mean_hi = stats.mean[begin];
    for (int c = begin; c < end; ++c) {
      mean_lo = std::min<double>(mean_lo, stats.mean[c]);
      mean_hi = std::max<double>(mean_hi, stats.mean[c]);
    }
    std::printf("  %-30s dims %2d-%2d  mean %s%.4f", kGroupNames[g], begin, end - 1,
                end - begin > 1 ? "in " : "", mean_lo);
    if (end - begin > 1) std::printf("..%.4f", mean_hi);
    std::printf("  std %.4f\n", stats.std[begin]);
  }
  return 0;
}

}  // namespace

const Command kDataStatsCommand{"data", "stats", "summarise a dataset folder", kUsage, run};

}  // namespace xmogen::cli
