#include "app/cli/preview_renderer.h"

#include "core/stick_figure_render.h"

#include <cstdio>
#include <stdexcept>
#include <string>

#ifdef XMOGEN_HAVE_RENDER
#include "render/clip_preview.h"
#include "render/offscreen_context.h"
#endif

namespace xmogen::cli {

namespace {

#ifdef XMOGEN_HAVE_RENDER
// One context per process, made on first use (a CLI run that writes no preview makes none).
// nullptr after a failure, which is reported once and not retried.
render::OffscreenContext* context(std::string* why = nullptr) {
  static std::unique_ptr<render::OffscreenContext> context;
  static std::string failure;
  static bool tried = false;
  if (!tried) {
    tried = true;
    try {
      context = render::OffscreenContext::create();
    } catch (const std::exception& e) {
      failure = e.what();
      std::fprintf(stderr, "warning: %s; previews fall back to the software stick figure\n",
                   failure.c_str());
    }
  }
  if (why) *why = failure;
  if (context) context->makeCurrent();
  return context.get();
}

class PreviewFrames final : public GlFrameSource {
 public:
  PreviewFrames(render::OffscreenContext& c, const MotionClip& clip, BodyPlan plan, double fps,
                const render::ClipPreviewOptions& o)
      : preview_(c, clip, plan, fps, o) {}
  int frames() const override { return preview_.frames(); }
  RgbImage frame(int t) override { return preview_.renderFrame(t); }

 private:
  render::ClipPreview preview_;
};
#endif

}  // namespace

decltype(ClipExportOptions::gif_preview) gifPreview() {
#ifdef XMOGEN_HAVE_RENDER
  return [](const MotionClip& clip, BodyPlan plan, double fps) -> GifAnimation {
    if (render::OffscreenContext* c = context()) return render::renderClipGif(*c, clip, plan, fps);
    StickFigureOptions o;
    o.fps = fps;
    return renderStickFigureGif(clip, plan, o);
  };
#else
  return {};
#endif
}

std::unique_ptr<GlFrameSource> glFrameSource(const MotionClip& clip, BodyPlan plan, double fps,
                                             int width, int height) {
#ifdef XMOGEN_HAVE_RENDER
  if (render::OffscreenContext* c = context()) {
    render::ClipPreviewOptions o;
    o.width = width;
    o.height = height;
    return std::make_unique<PreviewFrames>(*c, clip, plan, fps, o);
  }
#endif
  return nullptr;
}

std::string previewRendererDescription() {
#ifdef XMOGEN_HAVE_RENDER
  std::string why;
  if (render::OffscreenContext* c = context(&why))
    return std::string("GL, ") + c->description() + " via " + render::glBackendName(c->backend());
  return "software stick figure (no GL context: " + why + ")";
#else
  return "software stick figure (built without render/)";
#endif
}

}  // namespace xmogen::cli
