#include "app/cli/fps_option.h"

#include <stdexcept>

#include "core/clip_export.h"
#include "core/motion_clip.h"

namespace xmogen::cli {

double exportFpsOption(const Args& args, const std::vector<std::filesystem::path>& outs,
                       double fallback) {
  const double fps = args.getDouble("fps", fallback);
  if (args.has("fps") && (!(fps > 0) || fps > 1000))
    throw UsageError("--fps must be in (0, 1000], got '" + args.get("fps") + "'");
  for (const std::filesystem::path& out : outs) {
    try {
      exportFps(out, fps, kFps);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--fps: ") + e.what());
    }
  }
  return fps;
}

}  // namespace xmogen::cli
