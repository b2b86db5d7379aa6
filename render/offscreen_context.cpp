#include "render/offscreen_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace xmogen::render {

namespace {

constexpr int kTokenSize = 16;  // the context's own surface; drawing goes to FBOs

// Mesa's OSMesa and its EGL share one GL dispatch per thread. Binding or destroying an OSMesa
// context takes it over, while EGL still counts its own context as current on the thread and
// treats making it current again as nothing to do, so its GL calls would reach no context. Set
// when OSMesa touched this thread's dispatch; the next EGL makeCurrent then binds afresh.
thread_local bool osmesa_took_dispatch = false;

class EglDeviceContext final : public OffscreenContext {
 public:
  // Returns nullptr and sets *why when EGL offers no device that gives a 3.3 core context.
  static std::unique_ptr<EglDeviceContext> tryCreate(std::string* why) {
    auto query_devices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    auto platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!query_devices || !platform_display) {
      *why = "EGL lacks EGL_EXT_device_enumeration / EGL_EXT_platform_device";
      return nullptr;
    }
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (!query_devices(16, devices, &count) || count == 0) {
      *why = "EGL lists no devices";
      return nullptr;
    }
    std::string answers;
    for (EGLint i = 0; i < count; ++i) {
      auto context = std::unique_ptr<EglDeviceContext>(new EglDeviceContext);
      std::string answer;
      if (context->open(platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr), &answer))
        return context;
      answers += (answers.empty() ? "" : "; ") + ("device " + std::to_string(i) + ": " + answer);
    }
    *why = answers;
    return nullptr;
  }

  ~EglDeviceContext() override {
    if (display_ == EGL_NO_DISPLAY) return;
    // Release only our own binding: eglMakeCurrent(NO_CONTEXT) unbinds whatever context this
    // thread holds, whichever display it came from. A context still current on another thread
    // is only marked for deletion by eglDestroyContext and goes when that thread lets it go.
    if (eglGetCurrentContext() == context_)
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (surface_ != EGL_NO_SURFACE) eglDestroySurface(display_, surface_);
    if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
    // Not eglTerminate: the display is shared per device, and another context (or ImGui's
    // loader) of this process may still use it.
  }

  GlBackend backend() const override { return GlBackend::kEglDevice; }
  void makeCurrent() override {
    if (osmesa_took_dispatch && eglGetCurrentContext() == context_)
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    osmesa_took_dispatch = false;
    if (!eglMakeCurrent(display_, surface_, surface_, context_))
      throw std::runtime_error("eglMakeCurrent failed (EGL error " + hex(eglGetError()) + ")");
  }
  GlProcLoader procLoader() const override {
    return [](const char* name) { return reinterpret_cast<void*>(eglGetProcAddress(name)); };
  }

 private:
  static std::string hex(EGLint e) {
    char text[16];
    std::snprintf(text, sizeof text, "0x%04x", static_cast<unsigned>(e));
    return text;
  }

  bool open(EGLDisplay display, std::string* why) {
    EGLint major = 0, minor = 0;
    if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor)) {
      *why = "eglInitialize failed (" + hex(eglGetError()) + ")";
      return false;
    }
    display_ = display;
    const EGLint config_attributes[] = {EGL_SURFACE_TYPE,
                                        EGL_PBUFFER_BIT,
                                        EGL_RENDERABLE_TYPE,
                                        EGL_OPENGL_BIT,
                                        EGL_RED_SIZE,
                                        8,
                                        EGL_GREEN_SIZE,
                                        8,
                                        EGL_BLUE_SIZE,
                                        8,
                                        EGL_ALPHA_SIZE,
                                        8,
                                        EGL_DEPTH_SIZE,
                                        24,
                                        EGL_NONE};
    EGLConfig config;
    EGLint configs = 0;
    if (!eglChooseConfig(display, config_attributes, &config, 1, &configs) || configs < 1) {
      *why = "no RGBA8/depth24 pbuffer config for desktop OpenGL";
      return false;
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
      *why = "eglBindAPI(EGL_OPENGL_API) failed";
      return false;
    }
    const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                         3,
                                         EGL_CONTEXT_MINOR_VERSION,
                                         3,
                                         EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                         EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                         EGL_NONE};
    context_ = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attributes);
    if (context_ == EGL_NO_CONTEXT) {
      *why = "no OpenGL 3.3 core context (" + hex(eglGetError()) + ")";
      return false;
    }
    const EGLint pbuffer_attributes[] = {EGL_WIDTH, kTokenSize, EGL_HEIGHT, kTokenSize, EGL_NONE};
    surface_ = eglCreatePbufferSurface(display, config, pbuffer_attributes);
    if (surface_ == EGL_NO_SURFACE || !eglMakeCurrent(display, surface_, surface_, context_)) {
      *why = "pbuffer or eglMakeCurrent failed (" + hex(eglGetError()) + ")";
      return false;
    }
    gl_ = loadGlApi(procLoader());
    return true;
  }

  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  EGLSurface surface_ = EGL_NO_SURFACE;
};

class OsMesaContextImpl final : public OffscreenContext {
 public:
  static std::unique_ptr<OsMesaContextImpl> tryCreate(std::string* why) {
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              24,
                              OSMESA_PROFILE,
                              OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION,
                              3,
                              OSMESA_CONTEXT_MINOR_VERSION,
                              3,
                              0};
    auto context = std::unique_ptr<OsMesaContextImpl>(new OsMesaContextImpl);
    context->context_ = OSMesaCreateContextAttribs(attributes, nullptr);
    if (!context->context_) {
      *why = "OSMesaCreateContextAttribs gave no OpenGL 3.3 core context";
      return nullptr;
    }
    context->buffer_.assign(kTokenSize * kTokenSize * 4, 0);
    context->makeCurrent();
    context->gl_ = loadGlApi(context->procLoader());
    return context;
  }

  ~OsMesaContextImpl() override {
    if (!context_) return;
    OSMesaDestroyContext(context_);
    osmesa_took_dispatch = true;
  }
  GlBackend backend() const override { return GlBackend::kOsMesa; }
  void makeCurrent() override {
    osmesa_took_dispatch = true;
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, kTokenSize, kTokenSize))
      throw std::runtime_error("OSMesaMakeCurrent failed");
  }
  GlProcLoader procLoader() const override {
    return [](const char* name) { return reinterpret_cast<void*>(OSMesaGetProcAddress(name)); };
  }

 private:
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> buffer_;
};

GlBackend backendFromEnvironment() {
  const char* value = std::getenv("XMOGEN_GL_BACKEND");
  if (!value || !*value || !std::strcmp(value, "auto")) return GlBackend::kAuto;
  if (!std::strcmp(value, "egl")) return GlBackend::kEglDevice;
  if (!std::strcmp(value, "osmesa")) return GlBackend::kOsMesa;
  throw std::runtime_error(std::string("XMOGEN_GL_BACKEND: expected egl, osmesa or auto, got '") +
                           value + "'");
}

}  // namespace

const char* glBackendName(GlBackend backend) {
  switch (backend) {
    case GlBackend::kAuto:
      return "auto";
    case GlBackend::kEglDevice:
      return "egl";
    case GlBackend::kOsMesa:
      return "osmesa";
  }
  return "?";
}

std::unique_ptr<OffscreenContext> OffscreenContext::create(GlBackend backend) {
  if (backend == GlBackend::kAuto) backend = backendFromEnvironment();
  std::string tried;
  if (backend != GlBackend::kOsMesa) {
    std::string why;
    try {
      if (auto context = EglDeviceContext::tryCreate(&why)) return context;
    } catch (const std::runtime_error& e) {  // a context without every 3.3 function
      why = e.what();
    }
    tried = "EGL device: " + why;
  }
  if (backend != GlBackend::kEglDevice) {
    std::string why;
    try {
      if (auto context = OsMesaContextImpl::tryCreate(&why)) return context;
    } catch (const std::runtime_error& e) {
      why = e.what();
    }
    tried += (tried.empty() ? "" : "; ") + ("OSMesa: " + why);
  }
  throw std::runtime_error("no offscreen OpenGL 3.3 context (" + tried +
                           "); install libegl1 and libgl1-mesa-dri, or libosmesa6");
}

OffscreenContext& OffscreenContext::ofThisThread() {
  // Destroyed when the thread ends, on that thread: C++ thread_local destructors run before
  // EGL's own per-thread cleanup (glibc: __call_tls_dtors, then the pthread key destructors).
  thread_local std::unique_ptr<OffscreenContext> context;
  if (!context) context = create();
  context->makeCurrent();
  return *context;
}

std::string OffscreenContext::description() const {
  const auto text = [&](GLenum name) {
    const GLubyte* s = gl_.GetString(name);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return text(GL_RENDERER) + " | " + text(GL_VERSION);
}

}  // namespace xmogen::render
