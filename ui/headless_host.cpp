#include "ui/headless_host.h"

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <stdexcept>

#include "ui/key_codes.h"

namespace xmogen::ui {

namespace {

// io.KeyMap as ImGui's GLFW backend fills it (GLFW key codes), so key presses injected here
// reach the panels exactly as the window's would.
void mapKeysLikeGlfw(ImGuiIO& io) {
  io.KeyMap[ImGuiKey_Tab] = keys::kTab;
  io.KeyMap[ImGuiKey_LeftArrow] = keys::kLeft;
  io.KeyMap[ImGuiKey_RightArrow] = keys::kRight;
  io.KeyMap[ImGuiKey_UpArrow] = keys::kUp;
  io.KeyMap[ImGuiKey_DownArrow] = keys::kDown;
  io.KeyMap[ImGuiKey_PageUp] = keys::kPageUp;
  io.KeyMap[ImGuiKey_PageDown] = keys::kPageDown;
  io.KeyMap[ImGuiKey_Home] = keys::kHome;
  io.KeyMap[ImGuiKey_End] = keys::kEnd;
  io.KeyMap[ImGuiKey_Insert] = keys::kInsert;
  io.KeyMap[ImGuiKey_Delete] = keys::kDelete;
  io.KeyMap[ImGuiKey_Backspace] = keys::kBackspace;
  io.KeyMap[ImGuiKey_Space] = keys::kSpace;
  io.KeyMap[ImGuiKey_Enter] = keys::kEnter;
  io.KeyMap[ImGuiKey_Escape] = keys::kEscape;
  io.KeyMap[ImGuiKey_KeyPadEnter] = keys::kKeypadEnter;
  io.KeyMap[ImGuiKey_A] = keys::kA;
  io.KeyMap[ImGuiKey_C] = keys::kC;
  io.KeyMap[ImGuiKey_V] = keys::kV;
  io.KeyMap[ImGuiKey_X] = keys::kX;
  io.KeyMap[ImGuiKey_Y] = keys::kY;
  io.KeyMap[ImGuiKey_Z] = keys::kZ;
}

}  // namespace

HeadlessStudio::HeadlessStudio(StudioController& controller, int width, int height)
    : width_(width), height_(height) {
  context_ = render::OffscreenContext::create(render::GlBackend::kEglDevice);
  IMGUI_CHECKVERSION();
  imgui_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(imgui_);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // tests leave no imgui.ini behind
  io.DisplaySize = {static_cast<float>(width), static_cast<float>(height)};
  mapKeysLikeGlfw(io);
  ImGui::StyleColorsDark();
  if (!ImGui_ImplOpenGL3_Init("#version 330")) {
    ImGui::DestroyContext(imgui_);
    throw std::runtime_error("ImGui's OpenGL3 backend did not start in the EGL context");
  }
  // Single-sample, like the window: the 3-D view brings its own MSAA (StudioUi::draw).
  target_ = std::make_unique<render::RenderTarget>(context_->gl(), width, height, 0);
  renderer_ = std::make_unique<render::SkeletonRenderer>(context_->gl());
  ui_ = std::make_unique<StudioUi>(controller);
}

HeadlessStudio::~HeadlessStudio() {
  try {
    context_->makeCurrent();
  } catch (const std::exception&) {
    // The GL objects go with the context anyway; ImGui's context is still ours to free.
  }
  ImGui::SetCurrentContext(imgui_);
  ui_.reset();
  renderer_.reset();
  target_.reset();
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext(imgui_);
}

void HeadlessStudio::frame(double dt) {
  context_->makeCurrent();
  ImGui::SetCurrentContext(imgui_);
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = {static_cast<float>(width_), static_cast<float>(height_)};
  io.DeltaTime = static_cast<float>(dt > 0 ? dt : 1e-4);
  io.KeyCtrl = io.KeysDown[keys::kLeftControl] || io.KeysDown[keys::kRightControl];
  io.KeyShift = io.KeysDown[keys::kLeftShift] || io.KeysDown[keys::kRightShift];
  io.KeyAlt = io.KeysDown[keys::kLeftAlt] || io.KeysDown[keys::kRightAlt];
  io.KeySuper = io.KeysDown[keys::kLeftSuper] || io.KeysDown[keys::kRightSuper];
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  ui_->frame();
  ImGui::Render();
  target_->bind();
  ui_->draw(*renderer_, width_, height_, 1);
  // Wait until the frame is drawn, as a window's swap does: llvmpipe would otherwise queue
  // frames (timings would measure queueing, and the queue drains only at exit).
  context_->gl().Finish();
  render::throwOnGlErrors(context_->gl(), "a studio frame");
  io.MouseWheel = 0;  // a wheel notch lasts one frame
}

void HeadlessStudio::mouseMove(float x, float y) { ImGui::GetIO().MousePos = {x, y}; }

void HeadlessStudio::mouseButton(int button, bool down) {
  if (button >= 0 && button < 5) ImGui::GetIO().MouseDown[button] = down;
}

void HeadlessStudio::wheel(float notches) { ImGui::GetIO().MouseWheel += notches; }

void HeadlessStudio::key(int glfw_key, bool down) {
  if (glfw_key >= 0 && glfw_key < 512) ImGui::GetIO().KeysDown[glfw_key] = down;
}

void HeadlessStudio::type(const std::string& utf8) {
  ImGui::GetIO().AddInputCharactersUTF8(utf8.c_str());
  frame();
}

void HeadlessStudio::press(int glfw_key, bool ctrl, bool shift) {
  if (ctrl) key(keys::kLeftControl, true);
  if (shift) key(keys::kLeftShift, true);
  key(glfw_key, true);
  frame();
  key(glfw_key, false);
  if (ctrl) key(keys::kLeftControl, false);
  if (shift) key(keys::kLeftShift, false);
  frame();
}

void HeadlessStudio::drag(float x0, float y0, float x1, float y1, int button) {
  mouseMove(x0, y0);
  frame();
  mouseButton(button, true);
  frame();
  constexpr int kSteps = 6;
  for (int i = 1; i <= kSteps; ++i) {
    mouseMove(x0 + (x1 - x0) * i / kSteps, y0 + (y1 - y0) * i / kSteps);
    frame();
  }
  mouseButton(button, false);
  frame();
}

void HeadlessStudio::click(float x, float y, int button) {
  mouseMove(x, y);
  frame();
  mouseButton(button, true);
  frame();
  mouseButton(button, false);
  frame();
}

}  // namespace xmogen::ui
