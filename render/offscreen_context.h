// An OpenGL 3.3 core context with no display, for `xmogen render`, the demo's previews and the
// render and UI tests. Chosen at start, as Polyscope picks its backend: the EGL device platform
// first (headless EGL on any driver: Mesa's llvmpipe here, a GPU's device elsewhere), OSMesa when
// EGL has no usable device. XMOGEN_GL_BACKEND=egl or =osmesa forces one (a test of each).
//
// The context draws into framebuffers the caller makes (render/render_target.h); its own
// surface is a token 16 x 16 pbuffer or buffer.
#pragma once

#include <memory>
#include <string>

#include "render/gl_api.h"

namespace xmogen::render {

enum class GlBackend { kAuto, kEglDevice, kOsMesa };

const char* glBackendName(GlBackend backend);  // "auto", "egl", "osmesa"

class OffscreenContext {
 public:
  // Creates the context and makes it current on this thread. kAuto: XMOGEN_GL_BACKEND if set,
  // else EGL then OSMesa. Throws std::runtime_error saying what each backend it tried answered.
  static std::unique_ptr<OffscreenContext> create(GlBackend backend = GlBackend::kAuto);
  // The calling thread's own context, made on its first call and kept until the thread ends;
  // made current on every call. For worker threads that render now and then (the studio's
  // export job): one context for the thread's life instead of a context made and destroyed per
  // job while another thread draws (creating and tearing down contexts on a display that another
  // thread renders through is where drivers are least exercised).
  static OffscreenContext& ofThisThread();
  // Releases the context from this thread only if it is current here (never another context of
  // this thread), then destroys it.
  virtual ~OffscreenContext() = default;

  virtual GlBackend backend() const = 0;
  // Makes the context current on the calling thread (one thread at a time).
  virtual void makeCurrent() = 0;
  // The context's function loader (what gl() was loaded with; ImGui's backend has its own).
  virtual GlProcLoader procLoader() const = 0;

  const GlApi& gl() const { return gl_; }
  // GL_RENDERER and GL_VERSION, for logs: "llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 (Core ...)".
  std::string description() const;

 protected:
  GlApi gl_;
};

}  // namespace xmogen::render
