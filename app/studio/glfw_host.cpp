#include "app/studio/glfw_host.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <stdexcept>

#include "core/png_writer.h"

namespace xmogen::studio {

namespace {

std::string g_last_glfw_error;

void onGlfwError(int code, const char* description) {
  g_last_glfw_error = description ? description : ("error " + std::to_string(code));
}

// render::GlProcLoader over GLFW's loader (a function pointer returned as a data pointer, as
// every GL loader does).
void* glfwProc(const char* name) { return reinterpret_cast<void*>(glfwGetProcAddress(name)); }

}  // namespace

GlfwHost::GlfwHost(ui::StudioController& controller, int width, int height)
    : controller_(controller) {
  glfwSetErrorCallback(onGlfwError);
  if (!glfwInit())
    throw std::runtime_error("no display (set DISPLAY or use --headless)" +
                             (g_last_glfw_error.empty() ? "" : ": " + g_last_glfw_error));
  glfw_ = true;
  try {
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    // A single-sample window: ImGui anti-aliases its own shapes, and the 3-D view has its own
    // 4x MSAA framebuffer blitted in (blitting into a multisampled window needs matching
    // formats; and multisampling the whole UI costs several times its fill under software GL).
    glfwWindowHint(GLFW_SAMPLES, 0);
    window_ = glfwCreateWindow(width, height, "xmogen studio", nullptr, nullptr);
    if (!window_)
      throw std::runtime_error("could not open an OpenGL 3.3 core window" +
                               (g_last_glfw_error.empty() ? "" : ": " + g_last_glfw_error));
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(1);
    gl_ = render::loadGlApi(glfwProc);

    IMGUI_CHECKVERSION();
    imgui_ = ImGui::CreateContext();
    ImGui::SetCurrentContext(imgui_);
    ImGui::GetIO().IniFilename = nullptr;  // the panels have a fixed layout: no imgui.ini
    ImGui::StyleColorsDark();
    glfw_backend_ = ImGui_ImplGlfw_InitForOpenGL(window_, true);
    if (!glfw_backend_) throw std::runtime_error("ImGui's GLFW backend did not start");
    gl3_backend_ = ImGui_ImplOpenGL3_Init("#version 330");
    if (!gl3_backend_) throw std::runtime_error("ImGui's OpenGL3 backend did not start");
    renderer_ = std::make_unique<render::SkeletonRenderer>(gl_);
    ui_ = std::make_unique<ui::StudioUi>(controller_);
    updateTitle();
  } catch (...) {
    release();
    throw;
  }
}

GlfwHost::~GlfwHost() { release(); }

void GlfwHost::release() {
  if (!glfw_) return;
  glfw_ = false;
  if (window_) glfwMakeContextCurrent(window_);
  ui_.reset();
  renderer_.reset();
  if (gl3_backend_) ImGui_ImplOpenGL3_Shutdown();
  if (glfw_backend_) ImGui_ImplGlfw_Shutdown();
  gl3_backend_ = glfw_backend_ = false;
  if (imgui_) ImGui::DestroyContext(imgui_);
  imgui_ = nullptr;
  if (window_) glfwDestroyWindow(window_);
  window_ = nullptr;
  glfwTerminate();
}

bool GlfwHost::closeRequested() const { return glfwWindowShouldClose(window_); }

bool GlfwHost::frame() {
  glfwPollEvents();
  // A close with changes that could not be autosaved asks first (StudioUi::confirmQuit): the
  // window stays until the prompt's "Quit without them", or a close once they are kept.
  if (closeRequested() || ui_->quitConfirmed()) {
    if (ui_->confirmQuit()) return false;
    glfwSetWindowShouldClose(window_, GLFW_FALSE);
  }
  render(nullptr);
  return true;
}

void GlfwHost::screenshotNextFrame(const std::filesystem::path& png) {
  glfwPollEvents();
  render(&png);
}

void GlfwHost::render(const std::filesystem::path* capture) {
  ImGui::SetCurrentContext(imgui_);
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  ui_->frame();
  ImGui::Render();

  int fb_w = 0, fb_h = 0, win_w = 0, win_h = 0;
  glfwGetFramebufferSize(window_, &fb_w, &fb_h);
  glfwGetWindowSize(window_, &win_w, &win_h);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl_.Viewport(0, 0, fb_w, fb_h);
  const glm::vec3 bg = renderer_->colours.background;
  gl_.ClearColor(bg.r, bg.g, bg.b, 1);
  gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  if (fb_w > 0 && fb_h > 0)  // a minimised window has no framebuffer to draw into
    ui_->draw(*renderer_, fb_w, fb_h, win_w > 0 ? static_cast<float>(fb_w) / win_w : 1.0f);

  if (capture) {
    // The default framebuffer's back buffer, before the swap (multisampled: resolved by the read).
    RgbImage shot(fb_w, fb_h);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
    std::vector<uint8_t> rows(static_cast<size_t>(fb_w) * fb_h * 3);
    gl_.ReadPixels(0, 0, fb_w, fb_h, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
    const size_t stride = static_cast<size_t>(fb_w) * 3;
    for (int y = 0; y < fb_h; ++y)  // GL's rows start at the bottom
      std::copy_n(&rows[(fb_h - 1 - y) * stride], stride, &shot.rgb[y * stride]);
    writePng(*capture, shot);
  }
  glfwSwapBuffers(window_);
  ++frames_;
  updateTitle();
}

void GlfwHost::updateTitle() {
  const std::string title = "xmogen studio - " + controller_.projectPath().filename().string() +
                            (controller_.unsaved() ? " *" : "");
  if (title != title_) glfwSetWindowTitle(window_, title.c_str());
  title_ = title;
}

}  // namespace xmogen::studio
