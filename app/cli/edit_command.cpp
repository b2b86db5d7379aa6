// xmogen edit IN --mask A:B --prompt "..." --out FILE: regenerate a segment of a clip (inpainting).
#include <cstdio>
#include <string>
#include <vector>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/generation_args.h"
#include "core/clip_edit.h"
#include "core/clip_io.h"

namespace xmogen::cli {

namespace {

std::string usage() {
  return std::string(
             "usage: xmogen edit IN.npy --mask A:B --prompt \"PROMPT\" --out FILE [--species "
             "NAME]\n"
             "                   [--seed S] [options]\n"
             "\n"
             "Regenerates frames A..B (inclusive, 20 fps) of a clip of joint positions from the\n"
             "prompt. Frames outside the mask are written back bit for bit; the regenerated\n"
             "segment is moved so that the root meets the clip at both edges. The clip keeps its\n"
             "own bone lengths.\n"
             "\n"
             "  --mask A:B           frames to regenerate\n"
             "  --prompt TEXT        what happens in the masked frames\n"
             "  --species NAME       who performs the clip (default human)\n"
             "  --seed S             random seed (default 0)\n") +
         kModelOptionsHelp + kExportOptionsHelp;
}
const std::string kUsage = usage();

FrameRange parseMask(const std::string& text) {
  const size_t colon = text.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    size_t used_a = 0, used_b = 0;
    const int a = std::stoi(text.substr(0, colon), &used_a);
    const int b = std::stoi(text.substr(colon + 1), &used_b);
    if (used_a != colon || used_b != text.size() - colon - 1) throw std::invalid_argument("junk");
    return {a, b};
  } catch (const std::exception&) {
    throw UsageError("--mask expects FIRST:LAST frame numbers, e.g. 40:80, got '" + text + "'");
  }
}

int run(const std::vector<std::string>& argv) {
  const Args args(argv, generationValueOptions({"mask", "prompt", "species", "seed"}),
                  generationFlagOptions({"no-mesh"}));
  if (args.positionals().size() != 1) throw UsageError("expected one input clip IN.npy");
  const std::filesystem::path out = outputPath(args);
  [[maybe_unused]] const FrameRange mask = parseMask(args.get("mask"));
  [[maybe_unused]] const std::string prompt = args.get("prompt");
  [[maybe_unused]] const uint64_t seed = static_cast<uint64_t>(args.getInt("seed", 0, 0, 1L << 62));
#if XMOGEN_HAVE_TORCH
  const MotionClip clip = readClipNpy(args.positionals()[0]);
  OpenedModel opened = openModel(args);
  const GeneratedMotion m =
      opened.model->edit(clip, args.get("species", "human"), mask, prompt, seed, opened.settings);
  writeMotion(out, m, args);
  std::printf("%s: frames %d:%d of %d regenerated -> %s\n", args.positionals()[0].c_str(),
              mask.first, mask.last, clip.frames, out.string().c_str());
  return 0;
#else
  throwNoModels();
#endif
}

}  // namespace

const Command kEditCommand{"edit", "", "regenerate a segment of a clip from a prompt (inpainting)",
                           kUsage.c_str(), run};

}  // namespace xmogen::cli
