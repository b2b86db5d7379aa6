// xmogen generate "PROMPT" --species NAME [--frames N] [--seed S] --out FILE: text -> motion with
// the model bundle (models/xmogen_model.h).
#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/generation_args.h"
#include "app/cli/progress_bar.h"
#include "core/bones_file.h"
#include "core/studio_project.h"  // kMaxVariants, the studio's bound too

namespace xmogen::cli {

namespace {

std::string usage() {
  return std::string(
             "usage: xmogen generate \"PROMPT\" --species NAME --out FILE.glb|.bvh|.npy|.gif\n"
             "                       [--out FILE2 ...] [--frames N] [--seed S] [--variants K]\n"
             "                       [options]\n"
             "\n"
             "Generates the motion the prompt describes for a species (a species-table id or any\n"
             "animal or person WordNet knows: unseen ones get their skeleton from the CGAE "
             "prior).\n"
             "The same seed gives the same bytes. With --variants K, K motions (seeds S..S+K-1)\n"
             "are generated in one batch and written to FILE-1.ext .. FILE-K.ext. --out may be\n"
             "given several times: the same motion written in each format.\n"
             "\n"
             "  --species NAME       who performs it (default human)\n"
             "  --frames N           length at 20 fps (default: predicted from the prompt)\n"
             "  --seed S             random seed (default 0)\n"
             "  --variants K         how many motions (default 1)\n"
             "  --individual T       sample the individual's bones with temperature T\n"
             "                       (default 0: the species' typical member)\n"
             "  --bones FILE         generate on these bone lengths instead (your rig's, or a\n"
             "                       T-pose from xmogen tpose --out FILE.json, edited): JSON\n"
             "                       {\"bones\": [24 lengths in metres, bone parent(j) -> j]}\n") +
         kModelOptionsHelp + kExportOptionsHelp;
}
const std::string kUsage = usage();

[[maybe_unused]] std::filesystem::path variantPath(const std::filesystem::path& out, int k,
                                                   int variants) {
  if (variants == 1) return out;
  return out.parent_path() /
         (out.stem().string() + "-" + std::to_string(k + 1) + out.extension().string());
}

int run(const std::vector<std::string>& argv) {
  const Args args(
      argv,
      generationValueOptions({"species", "frames", "seed", "variants", "individual", "bones"}),
      generationFlagOptions({"no-mesh"}));
  if (args.positionals().size() != 1)
    throw UsageError("expected one prompt (quote it: xmogen generate \"a dog trots\" ...)");
  const std::vector<std::filesystem::path> outs = outputPaths(args);
  [[maybe_unused]] const int variants =
      static_cast<int>(args.getInt("variants", 1, 1, kMaxVariants));
  [[maybe_unused]] const std::string prompt = args.positionals()[0];
  [[maybe_unused]] const std::string species = args.get("species", "human");
  [[maybe_unused]] const int frames = static_cast<int>(args.getInt("frames", 0, 1, 100000));
  [[maybe_unused]] const uint64_t seed = static_cast<uint64_t>(args.getInt("seed", 0, 0, 1L << 62));
  [[maybe_unused]] const double individual = args.getDouble("individual", 0);
  // MotionRequest::kMaxIndividualTemperature (models/xmogen_model.h; this file also builds
  // without LibTorch).
  constexpr double kMaxIndividual = 10;
  if (individual < 0 || individual > kMaxIndividual)
    throw UsageError("--individual expects a temperature in [0, 10], got '" +
                     args.get("individual") + "'");
  if (args.has("bones") && individual != 0)
    throw UsageError("--bones and --individual both choose the skeleton; give one of them");
  // Read before the model opens, so that a bad file fails fast and nothing is written.
  [[maybe_unused]] const std::optional<BoneLengths> bones =
      args.has("bones") ? std::optional<BoneLengths>(readBonesFile(args.get("bones")))
                        : std::nullopt;
#if XMOGEN_HAVE_TORCH
  const MotionRequest request{prompt, species, frames, seed, individual, bones};
  OpenedModel opened = openModel(args);
  std::vector<MotionRequest> requests;
  for (int k = 0; k < variants; ++k) {
    requests.push_back(request);
    requests.back().seed = request.seed + static_cast<uint64_t>(k);
  }
  const auto start = std::chrono::steady_clock::now();
  ProgressBar bar("generate", opened.settings.sampler.iterations);
  const std::vector<GeneratedMotion> motions =
      opened.model->generate(requests, opened.settings, [&](int i, int) { bar.update(i); });
  bar.finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (int k = 0; k < variants; ++k) {
    const GeneratedMotion& m = motions[static_cast<size_t>(k)];
    std::string written;
    for (const std::filesystem::path& out : outs) {
      const std::filesystem::path path = variantPath(out, k, variants);
      writeMotion(path, m, args);
      written += (written.empty() ? "" : ", ") + path.string();
    }
    const std::string skeleton = bones ? ", on the bones of " + args.get("bones") : "";
    std::printf("%s: %d frames (%.1f s) of %s (%s%s)%s\n", written.c_str(), m.clip.frames,
                m.clip.durationSeconds(), m.species.c_str(), m.resolved_as.c_str(),
                skeleton.c_str(),
                opened.settings.foot_cleanup
                    ? (", " + std::to_string(m.cleanup.contacts) + " foot contacts locked").c_str()
                    : "");
  }
  std::printf("generated %d motion%s in %.2f s\n", variants, variants == 1 ? "" : "s", seconds);
  return 0;
#else
  throwNoModels();
#endif
}

}  // namespace

const Command kGenerateCommand{"generate", "", "text -> motion for any species (needs a model)",
                               kUsage.c_str(), run};

}  // namespace xmogen::cli
