#include "app/cli/generation_args.h"

#include <stdexcept>
#include <utility>

#include "app/cli/fps_option.h"
#include "app/cli/preview_renderer.h"
#include "core/clip_export.h"
#include "core/species_table.h"

#if XMOGEN_HAVE_TORCH
#include <torch/torch.h>

#include "models/compute_threads.h"
#endif

namespace xmogen::cli {

std::set<std::string> modelValueOptions(std::set<std::string> own) {
  for (const char* o : {"model", "config", "threads", "iterations", "steps", "solver", "guidance",
                        "temperature", "guidance-schedule"})
    own.insert(o);
  return own;
}

std::set<std::string> generationValueOptions(std::set<std::string> own) {
  for (const char* o : {"out", "fps"}) own.insert(o);
  return modelValueOptions(std::move(own));
}

std::set<std::string> generationFlagOptions(std::set<std::string> own) {
  own.insert("no-cleanup");
  return own;
}

const char kModelOptionsHelp[] =
    "  --model DIR          model bundle (default resources/models/default)\n"
    "  --config NAME        refuse a bundle trained with another config\n"
    "  --iterations R       masked-generation iterations (default: the bundle's config)\n"
    "  --steps N            flow-head ODE steps per token (default: the bundle's config)\n"
    "  --solver euler|heun  ODE solver (default: the bundle's config)\n"
    "  --guidance W         classifier-free guidance weight (default: the bundle's config)\n"
    "  --temperature T      scale of the initial noise (default: the bundle's config)\n"
    "  --guidance-schedule constant|linear\n"
    "                       guidance at every iteration, or rising with the tokens known\n"
    "                       (default: the bundle's config)\n"
    "  --no-cleanup         keep the raw generated feet (no foot-contact cleanup)\n"
    "  --threads N          LibTorch threads (default: all cores)\n";

const char kExportOptionsHelp[] =
    "  --fps N              export frame rate, (0, 1000] (default 30 for .glb/.bvh, 20 for\n"
    "                       .npy/.gif; a .gif plays at most 50)\n"
    "  --no-mesh            a .glb with the armature only (default: with a mesh of the\n"
    "                       bones skinned to it, which viewers such as three.js draw)\n";

std::vector<std::filesystem::path> outputPaths(const Args& args) {
  const std::vector<std::string> given = args.getRepeated("out");
  if (given.empty()) throw UsageError("missing --out FILE");
  std::vector<std::filesystem::path> outs;
  for (const std::string& g : given) {
    const std::filesystem::path out = g;
    if (!isExportableExtension(out))
      throw UsageError(std::string("--out must end in ") + exportableExtensionsText() + ", got '" +
                       out.string() + "'");
    for (const std::filesystem::path& earlier : outs)
      if (earlier.lexically_normal() == out.lexically_normal())
        throw UsageError("--out " + out.string() + " is given twice");
    // Checked for every output before anything is made or written: with several --out, a
    // late failure would leave the earlier ones already replaced.
    const std::filesystem::path folder = out.has_parent_path() ? out.parent_path() : ".";
    std::error_code ec;
    if (!std::filesystem::is_directory(folder, ec))
      throw std::runtime_error("--out " + out.string() + ": folder " + folder.string() +
                               " does not exist");
    if (std::filesystem::is_directory(out, ec))
      throw std::runtime_error("--out " + out.string() + " is a folder; expected a file name");
    outs.push_back(out);
  }
  exportFpsOption(args, outs, 0);
  return outs;
}

std::filesystem::path outputPath(const Args& args) {
  const std::vector<std::filesystem::path> outs = outputPaths(args);
  if (outs.size() > 1)
    throw UsageError("--out: expected one file, got " + std::to_string(outs.size()));
  return outs.front();
}

void throwNoModels() {
  throw std::runtime_error("this xmogen was built without LibTorch (install libtorch-dev)");
}

#if XMOGEN_HAVE_TORCH
OpenedModel openModel(const Args& args) {
  if (args.has("threads")) setComputeThreads(static_cast<int>(args.getInt("threads", 0, 1, 256)));
  const std::filesystem::path dir = args.has("model") ? std::filesystem::path(args.get("model"))
                                                      : resourceDir() / "models" / "default";
  OpenedModel opened;
  opened.model = XMoGenModel::open(dir, args.get("config", ""));
  GenerationSettings& s = opened.settings = opened.model->defaultSettings();
  s.sampler.iterations = static_cast<int>(args.getInt("iterations", s.sampler.iterations, 1, 1000));
  s.sampler.ode_steps = static_cast<int>(args.getInt("steps", s.sampler.ode_steps, 1, 1000));
  if (args.has("solver")) {
    try {
      s.sampler.solver = parseOdeSolver(args.get("solver"));
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--solver: ") + e.what());
    }
  }
  s.sampler.guidance = args.getDouble("guidance", s.sampler.guidance);
  s.sampler.temperature = args.getDouble("temperature", s.sampler.temperature);
  if (args.has("guidance-schedule")) {
    try {
      s.sampler.guidance_schedule = parseGuidanceSchedule(args.get("guidance-schedule"));
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--guidance-schedule: ") + e.what());
    }
  }
  try {
    s.sampler.validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  s.foot_cleanup = !args.has("no-cleanup");
  return opened;
}

void writeMotion(const std::filesystem::path& out, const GeneratedMotion& motion,
                 const Args& args) {
  ClipExportOptions options;
  // 0: 30 fps for .glb/.bvh, the clip's own 20 fps for .npy (the dataset rate).
  options.fps = args.getDouble("fps", 0);
  options.gif_preview = gifPreview();
  options.gltf_bone_mesh = !args.has("no-mesh");
  exportClip(out, motion.plan, motion.clip, kFps, options);
}

#endif

}  // namespace xmogen::cli
