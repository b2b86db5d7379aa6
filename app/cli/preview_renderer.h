// The previews the CLI draws (.gif outputs of generate/export/convert/tpose, `xmogen render`):
// the GL renderer offscreen when this build has it (render/) and a context comes up, the
// software stick figure otherwise, said once on stderr.
#pragma once

#include <functional>
#include <memory>

#include "core/clip_export.h"
#include "core/rgb_image.h"

namespace xmogen::cli {

// For ClipExportOptions::gif_preview: empty (the stick figure) when there is no GL renderer.
decltype(ClipExportOptions::gif_preview) gifPreview();

// Full-colour frames of a clip at `fps`, width x height, from one camera framing the whole
// clip; nullptr when there is no GL renderer (the caller draws the stick figure).
class GlFrameSource {
 public:
  virtual ~GlFrameSource() = default;
  virtual int frames() const = 0;
  virtual RgbImage frame(int t) = 0;
};
std::unique_ptr<GlFrameSource> glFrameSource(const MotionClip& clip, BodyPlan plan, double fps,
                                             int width, int height);

// "GL (llvmpipe ... via egl)" or "software stick figure (no GL: why)", for the command's line.
std::string previewRendererDescription();

}  // namespace xmogen::cli
