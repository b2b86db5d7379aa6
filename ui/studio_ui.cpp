#include "ui/studio_ui.h"

#include <algorithm>

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

namespace xmogen::ui {

namespace {

// GL time a frame may spend on the 3-D view while its redraw is spread over frames (see draw()):
// with ~9 ms for the rest of a frame on llvmpipe with a generation taking one of two cores, the
// frame stays under the 20 ms target (`xmogen-studio --bench`).
constexpr double kBandBudgetMs = 3;

}  // namespace

StudioUi::StudioUi(StudioController& controller) : controller_(controller) {
  // Onion skins start off (as in most DCC tools): the "ghosts" checkbox turns them on, one
  // either side, 10 frames apart.
  style_.ghosts_before = 0;
  style_.ghosts_after = 0;
  style_.ghost_step = 10;
  if (const MotionService* s = controller_.service()) {
    request_.frames = std::clamp(request_.frames, s->minFrames(), s->maxFrames());
    request_.guidance = s->defaultGuidance();
  }
}

StudioUi::~StudioUi() = default;

void StudioUi::frame() {
  showDraftOfDocument();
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
  quitPrompt();
  shortcuts();
  reportFieldsToDraft();
}

void StudioUi::reportFieldsToDraft() {
  // Not when this frame opened or recovered a project: its draft is shown next frame, and the
  // fields of the one closed must not overwrite it.
  if (controller_.draftEpoch() == shown_draft_epoch_) controller_.setRequestDraft(fieldsAsDraft());
}

ProjectDraft StudioUi::fieldsAsDraft() const {
  ProjectDraft d;
  d.prompt = request_.prompt;
  d.species = request_.species;
  d.frames = request_.frames;
  d.seed = request_.seed;
  d.guidance = request_.guidance;
  d.final_quality = request_.quality == QualityPreset::kFinal;
  d.variants = request_.variants;
  d.bones = request_.bones;
  d.bones_source = request_.bones ? bones_source_ : "";
  d.invent_name = invent_name_;
  return d;
}

void StudioUi::showDraftOfDocument() {
  if (controller_.draftEpoch() == shown_draft_epoch_) return;
  shown_draft_epoch_ = controller_.draftEpoch();
  const ProjectDraft& d = controller_.draft();
  request_.prompt = d.prompt;
  request_.species = d.species;
  request_.frames = d.frames;
  request_.seed = d.seed;
  request_.guidance = d.guidance;
  request_.quality = d.final_quality ? QualityPreset::kFinal : QualityPreset::kDraft;
  request_.variants = std::max(1, d.variants);
  request_.bones = d.bones;
  bones_source_ = d.bones ? d.bones_source : "";
  invent_name_ = d.invent_name;
  // The sliders scale from the preview's lengths as saved.
  for (float& s : invent_scales_) s = 1;
}

void StudioUi::recoveryPrompt() {
  // Asked at the first frame, and again for each project opened since: a project opened later
  // may have its own autosave from a crash, which the first autosave would keep aside unasked.
  if (!recovery_checked_ || recovery_checked_for_ != controller_.documentEpoch()) {
    recovery_checked_ = true;
    recovery_checked_for_ = controller_.documentEpoch();
    std::string why;
    // Answered already (--recover at start): not asked again.
    if (!controller_.recoveryAnswered()) recovery_offer_ = controller_.recoveryOffer(&why);
    if (!why.empty() && why.find("cannot be used") != std::string::npos)
      controller_.say("autosave not offered (" + why + ")");  // damaged: said, kept, not used
    if (recovery_offer_) ImGui::OpenPopup("Recover unsaved work?");
  }
  if (ImGui::BeginPopupModal("Recover unsaved work?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("%s is newer than the project: the studio stopped before it was saved.",
                recovery_offer_ ? recovery_offer_->string().c_str() : "the autosave");
    const bool recover = ImGui::Button("Recover");
    const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
    recover_button_ = {lo.x, lo.y, hi.x - lo.x, hi.y - lo.y};
    if (recover) answerRecovery(true);
    ImGui::SameLine();
    if (ImGui::Button("Keep the saved project")) answerRecovery(false);
    if (!recovery_offer_) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
}

bool StudioUi::confirmQuit() {
  if (quit_confirmed_) return true;
  controller_.flushWrites();
  if (!controller_.unsaved()) return true;
  controller_.autosaveNow();
  controller_.flushWrites();
  if (!controller_.lastAutosaveFailed()) return true;
  quit_prompt_ = true;  // opened by the next frame's quitPrompt()
  return false;
}

void StudioUi::quitPrompt() {
  const char* title = "Quit without your changes?";
  // Not over another prompt: opening a popup at the root closes the one open (the recovery
  // prompt would be gone, and its autosave kept aside unasked). It opens once that is answered.
  if (quit_prompt_ && !ImGui::IsPopupOpen(title) &&
      !ImGui::IsPopupOpen("", ImGuiPopupFlags_AnyPopupId))
    ImGui::OpenPopup(title);
  if (ImGui::BeginPopupModal(title, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("The unsaved changes of %s could not be autosaved (see the status bar).",
                controller_.projectPath().string().c_str());
    ImGui::Text("Save them under another name in the History panel first, or quit without them.");
    if (ImGui::Button("Cancel")) {
      quit_prompt_ = false;
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Quit without them")) {
      quit_prompt_ = false;
      quit_confirmed_ = true;
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
}

void StudioUi::answerRecovery(bool recover) {
  // Declining keeps the autosave aside (FILE.autosave.declined), so a wrong click loses nothing.
  if (recovery_offer_) {
    if (recover)
      controller_.recover(*recovery_offer_);
    else
      controller_.declineRecovery(*recovery_offer_);
  }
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
  // The panels tile the window and never overlap: their background is the framebuffer's clear
  // colour (draw()), not a blended rectangle each. With software GL that fill was most of a
  // frame's ImGui cost.
  ImGui::Begin(name, nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBackground | extra_flags);
}

std::array<float, 3> StudioUi::panelBackground() {
  // The style's window background as it looked blended over black.
  const ImVec4 c = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
  return {c.x * c.w, c.y * c.w, c.z * c.w};
}

const render::ClipScene* StudioUi::sceneOfShown() {
  // A generation in progress shows its iterations as they fill in.
  const StudioController::LivePreview live = controller_.livePreview();
  if (live.clip) {
    if (!scene_ || scene_motion_ != live.clip.get()) {
      live_clip_ = live.clip;  // keeps the clip alive while the scene shows it
      scene_ = std::make_unique<render::ClipScene>(*live.clip, live.plan);
      ++scene_serial_;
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
      try {
        scene_ = std::make_unique<render::ClipScene>(*take->motion, controller_.planOf(*take));
      } catch (const std::exception& e) {  // a damaged take: said, not drawn
        if (scene_motion_ != take->motion.get())
          controller_.sayError(std::string("view: ") + e.what());
        scene_.reset();
        scene_motion_ = take->motion.get();
        shown_take_ = take->id;
        return nullptr;
      }
      ++scene_serial_;
      scene_motion_ = take->motion.get();
      scene_is_preview_ = false;
    }
    shown_take_ = take->id;
    return scene_.get();
  }
  shown_take_ = 0;
  if (preview) {
    // Rebuilt when the preview changes (a new name, a reroll, a bone slider).
    if (!scene_ || !scene_is_preview_ || preview_bones_ != preview->bones ||
        preview_plan_ != preview->plan) {
      MotionClip clip(1);
      clip.setFrame(0, preview->pose);
      scene_ = std::make_unique<render::ClipScene>(clip, preview->plan);
      ++scene_serial_;
      scene_motion_ = nullptr;
      scene_is_preview_ = true;
      preview_bones_ = preview->bones;
      preview_plan_ = preview->plan;
    }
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
  const int shown = scene_is_preview_ ? -2 : shown_take_;
  if (scene && (shown != framed_take_ || !camera_framed_)) {
    frameCameraOnShown();
    framed_take_ = shown;
    camera_framed_ = true;
  }
  // GL's viewport origin is bottom-left; ImGui's rectangles are top-left.
  const int x = static_cast<int>(viewport_.x * framebuffer_scale);
  const int w = std::max(1, static_cast<int>(viewport_.w * framebuffer_scale));
  const int h = std::max(1, static_cast<int>(viewport_.h * framebuffer_scale));
  const int y = framebuffer_height - static_cast<int>(viewport_.y * framebuffer_scale) - h;
  const render::GlApi& gl = renderer.gl();
  GLint target = 0;  // the host's framebuffer (0 for a window)
  gl.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target);

  // The 3-D view is drawn into its own framebuffer only when what it shows changed (another
  // frame, take, camera or style), and copied into place every frame: with software GL the
  // scene is most of a frame's cost, and most frames (a paused playhead, typing, a generation
  // between iterations) show the same picture.
  ViewKey key;
  key.scene = scene ? scene_serial_ : 0;
  key.frame = scene && !scene_is_preview_ ? controller_.playback.frame() : 0;
  key.camera = {camera_.yaw_deg,  camera_.pitch_deg, camera_.distance,
                camera_.target.x, camera_.target.y,  camera_.target.z};
  key.style = {style_.grid,     style_.shadows,       style_.trail,
               style_.contacts, style_.ghosts_before, style_.ghosts_after};
  // While a generation runs, its live preview (a new picture per sampler iteration, with the job
  // taking a core) is drawn at half resolution and scaled up: a quarter of the fill. The
  // finished take is drawn at full resolution.
  const int scale = controller_.livePreview().clip ? 2 : 1;
  key.width = std::max(1, w / scale);
  key.height = std::max(1, h / scale);
  if (!view_) view_ = std::make_unique<render::ProgressiveView>(gl);
  // Spread over frames (kBandBudgetMs of GL time a frame) while a job runs, and when what is
  // shown is another scene or size (a take that landed, a take picked, the live preview's last
  // picture scaled, the view before a resize): the old picture stands in for a few frames. Drawn
  // whole when the same scene moves (orbit, scrub, playback, a style toggle) and for the Invent
  // T-pose (it must appear at once, and follow its sliders): those answer in the same frame.
  // (view_key_ is set exactly when view_ has a picture to show.)
  const bool new_picture =
      view_key_ && (view_key_->scene != key.scene || view_key_->width != key.width ||
                    view_key_->height != key.height);
  const bool progressive = view_key_ && (controller_.busy() || (new_picture && !scene_is_preview_));
  if (view_key_ && *view_key_ == key) {
    // Back to what is shown (a toggle undone) before the newer picture was done: drop it.
    if (pending_key_) view_->cancel();
    pending_key_.reset();
  } else {
    // A picture being spread is finished first (a newer key waits for it): when pictures come
    // faster than they are drawn, the view still moves on.
    const bool pending_other = pending_key_ && !(*pending_key_ == key);
    if (!pending_key_ || (pending_other && !progressive)) {
      render::ViewPicture picture;
      if (scene) {
        const glm::vec3 lo = scene->boundsMin(), hi = scene->boundsMax();
        picture.scene = scene->at(key.frame, style_);
        picture.floor_centre = {0.5f * (lo.x + hi.x), 0.5f * (lo.z + hi.z)};
        picture.floor_radius =
            std::max({2.0f, 1.5f * glm::length(hi - lo), 3 * scene->boneRadius() / 0.02f});
      }
      picture.camera = camera_;
      picture.width = key.width;
      picture.height = key.height;
      view_->start(std::move(picture));
      pending_key_ = key;
    }
  }
  const bool completed =
      progressive ? view_->advanceWithin(renderer, kBandBudgetMs) : view_->advance(renderer, 0);
  if (pending_key_ && completed) {
    view_key_ = pending_key_;
    pending_key_.reset();
    ++view_redraws_;
  }
  gl.BindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(target));
  gl.Viewport(0, 0, framebuffer_width, framebuffer_height);
  const std::array<float, 3> background = panelBackground();
  gl.ClearColor(background[0], background[1], background[2], 1);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  view_->shown()->blitResolved(static_cast<GLuint>(target), x, y, w, h);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

}  // namespace xmogen::ui
