#include "ui/studio_ui.h"

#include <algorithm>

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

namespace xmogen::ui {

StudioUi::StudioUi(StudioController& controller) : controller_(controller) {
  style_.ghosts_before = 2;
  style_.ghosts_after = 2;
  style_.ghost_step = 8;
  if (const MotionService* s = controller_.service())
    request_.frames = std::clamp(request_.frames, s->minFrames(), s->maxFrames());
}

StudioUi::~StudioUi() = default;

void StudioUi::frame() {
  controller_.tick(ImGui::GetIO().DeltaTime);
  layout();
  promptPanel();
  speciesPanel();
  viewportPanel();
  timelinePanel();
  historyPanel();
  exportPanel();
  statusBar();
  recoveryPrompt();
  shortcuts();
}

void StudioUi::recoveryPrompt() {
  if (!recovery_checked_) {
    recovery_checked_ = true;
    std::string why;
    recovery_offer_ = controller_.recoveryOffer(&why);
    if (!why.empty()) controller_.say(why);  // a damaged autosave: said, kept, not offered
    if (recovery_offer_) ImGui::OpenPopup("Recover unsaved work?");
  }
  if (ImGui::BeginPopupModal("Recover unsaved work?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("%s is newer than the project: the studio stopped before it was saved.",
                recovery_offer_ ? recovery_offer_->string().c_str() : "the autosave");
    if (ImGui::Button("Recover")) answerRecovery(true);
    ImGui::SameLine();
    if (ImGui::Button("Keep the saved project")) answerRecovery(false);
    if (!recovery_offer_) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
}

void StudioUi::answerRecovery(bool recover) {
  // Declining keeps the autosave file (it is only replaced by the next autosave), so nothing
  // is lost by a wrong click.
  if (recover && recovery_offer_) controller_.recover(*recovery_offer_);
  recovery_offer_.reset();
}

// Fixed panels around the viewport (DESIGN §6's picture): prompt and species on the left,
// history and export on the right, the timeline along the bottom, the status bar under it.
void StudioUi::layout() {
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  layout_ = panelLayout(size.x, size.y);
  const PanelRect& v = layout_.viewport;
  viewport_ = {v.x, v.y, v.w, v.h};
}

void StudioUi::beginPanel(const char* name, const PanelRect& rect, int extra_flags) {
  ImGui::SetNextWindowPos({rect.x, rect.y});
  ImGui::SetNextWindowSize({rect.w, rect.h});
  ImGui::Begin(name, nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoSavedSettings | extra_flags);
}

const render::ClipScene* StudioUi::sceneOfShown() {
  // A generation in progress shows its iterations as they fill in.
  const StudioController::LivePreview live = controller_.livePreview();
  if (live.clip) {
    if (!scene_ || scene_motion_ != live.clip.get()) {
      live_clip_ = live.clip;  // keeps the clip alive while the scene shows it
      scene_ = std::make_unique<render::ClipScene>(*live.clip, live.plan);
      scene_motion_ = live.clip.get();
      scene_is_preview_ = false;
    }
    shown_take_ = 0;
    return scene_.get();
  }
  live_clip_.reset();
  const Take* take = controller_.selectedTake();
  const auto& preview = controller_.speciesPreview();
  // The Invent preview shows while no take is selected, or right after it arrived.
  if (take && take->motion) {
    if (!scene_ || scene_motion_ != take->motion.get() || scene_is_preview_) {
      scene_ = std::make_unique<render::ClipScene>(*take->motion, controller_.planOf(*take));
      scene_motion_ = take->motion.get();
      scene_is_preview_ = false;
    }
    shown_take_ = take->id;
    return scene_.get();
  }
  shown_take_ = 0;
  if (preview) {
    MotionClip clip(1);
    clip.setFrame(0, preview->pose);
    // Rebuilt every frame: the bone sliders change it live, and one frame is cheap.
    scene_ = std::make_unique<render::ClipScene>(clip, preview->plan);
    scene_motion_ = nullptr;
    scene_is_preview_ = true;
    return scene_.get();
  }
  scene_.reset();
  scene_motion_ = nullptr;
  return nullptr;
}

void StudioUi::frameCameraOnShown() {
  if (!scene_) return;
  camera_.frame(scene_->boundsMin(), scene_->boundsMax(),
                viewport_.w / std::max(1.0f, viewport_.h));
}

void StudioUi::draw(render::SkeletonRenderer& renderer, int framebuffer_width,
                    int framebuffer_height, float framebuffer_scale) {
  const render::ClipScene* scene = sceneOfShown();
  const int key = scene_is_preview_ ? -2 : shown_take_;
  if (scene && (key != framed_take_ || !camera_framed_)) {
    frameCameraOnShown();
    framed_take_ = key;
    camera_framed_ = true;
  }
  // GL's viewport origin is bottom-left; ImGui's rectangles are top-left.
  const int x = static_cast<int>(viewport_.x * framebuffer_scale);
  const int w = static_cast<int>(viewport_.w * framebuffer_scale);
  const int h = static_cast<int>(viewport_.h * framebuffer_scale);
  const int y = framebuffer_height - static_cast<int>(viewport_.y * framebuffer_scale) - h;
  const render::GlApi& gl = renderer.gl();
  gl.Viewport(0, 0, framebuffer_width, framebuffer_height);
  gl.ClearColor(0.11f, 0.11f, 0.12f, 1);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl.Enable(GL_SCISSOR_TEST);
  gl.Scissor(x, y, w, h);
  if (scene) {
    const glm::vec3 lo = scene->boundsMin(), hi = scene->boundsMax();
    const glm::vec2 centre(0.5f * (lo.x + hi.x), 0.5f * (lo.z + hi.z));
    const float radius =
        std::max({2.0f, 1.5f * glm::length(hi - lo), 3 * scene->boneRadius() / 0.02f});
    const int frame = scene_is_preview_ ? 0 : controller_.playback.frame();
    renderer.draw(scene->at(frame, style_), camera_, x, y, w, h, centre, radius);
  } else {
    renderer.draw(render::SceneFrame{}, camera_, x, y, w, h, {0, 0}, 6);
  }
  gl.Disable(GL_SCISSOR_TEST);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

}  // namespace xmogen::ui
