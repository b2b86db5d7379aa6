// xmogen transition A B --bridge K --out FILE: clip A, a generated bridge, clip B.
#include <cstdio>
#include <string>
#include <vector>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/generation_args.h"
#include "core/clip_io.h"
#if XMOGEN_HAVE_TORCH
#include "models/motion_codec.h"
#endif

namespace xmogen::cli {

namespace {

std::string usage() {
  return std::string(
             "usage: xmogen transition A.npy B.npy --bridge K --out FILE [--species-a NAME]\n"
             "                         [--species-b NAME] [--prompt TEXT] [--seed S] [options]\n"
             "\n"
             "Joins two clips of joint positions with a generated bridge of K frames (rounded up\n"
             "to a multiple of 4). A's frames are kept as they are and B is turned and moved to\n"
             "continue where the bridge ends. The model reads whole tokens of 4 frames, so A ends\n"
             "on its last frame 4n (frames 0-76 of an 80-frame A) and B keeps its frames 1-4m\n"
             "(1-56 of a 60-frame B); the line printed says which. A and B may be different\n"
             "species: bone lengths ease from A's to B's over the bridge.\n"
             "\n"
             "  --bridge K           bridge length in frames (20 fps)\n"
             "  --species-a NAME     who performs A (default human)\n"
             "  --species-b NAME     who performs B (default: A's)\n"
             "  --prompt TEXT        what happens in the bridge (default: unconditional)\n"
             "  --seed S             random seed (default 0)\n") +
         kModelOptionsHelp + kExportOptionsHelp;
}
const std::string kUsage = usage();

int run(const std::vector<std::string>& argv) {
  const Args args(argv,
                  generationValueOptions({"bridge", "species-a", "species-b", "prompt", "seed"}),
                  generationFlagOptions({"no-mesh"}));
  if (args.positionals().size() != 2) throw UsageError("expected two clips A.npy B.npy");
  const std::filesystem::path out = outputPath(args);
  [[maybe_unused]] const int bridge = static_cast<int>(args.getInt("bridge", 0, 1, 100000));
  if (!args.has("bridge")) throw UsageError("--bridge K is required");
  [[maybe_unused]] const std::string species_a = args.get("species-a", "human");
  [[maybe_unused]] const std::string species_b = args.get("species-b", species_a);
  [[maybe_unused]] const uint64_t seed = static_cast<uint64_t>(args.getInt("seed", 0, 0, 1L << 62));
#if XMOGEN_HAVE_TORCH
  const MotionClip a = readClipNpy(args.positionals()[0]);
  const MotionClip b = readClipNpy(args.positionals()[1]);
  OpenedModel opened = openModel(args);
  const GeneratedMotion m = opened.model->transition(a, species_a, b, species_b, bridge,
                                                     args.get("prompt", ""), seed, opened.settings);
  writeMotion(out, m, args);
  // What XMoGenModel::transition keeps of each clip (whole tokens, models/motion_codec.h).
  const int a_last = 4 * static_cast<int>(MotionCodec::tokensForFrames(a.frames));
  const int b_last = 4 * static_cast<int>(MotionCodec::tokensForFrames(b.frames));
  std::printf(
      "%s (frames 0-%d of %d) + a generated bridge + %s (frames 1-%d of %d): %d frames -> "
      "%s\n",
      args.positionals()[0].c_str(), a_last, a.frames, args.positionals()[1].c_str(), b_last,
      b.frames, m.clip.frames, out.string().c_str());
  return 0;
#else
  throwNoModels();
#endif
}

}  // namespace

const Command kTransitionCommand{"transition", "",
                                 "join two clips (any two species) with a generated bridge",
                                 kUsage.c_str(), run};

}  // namespace xmogen::cli
