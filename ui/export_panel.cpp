// The Export panel: the selected take (or its masked range) as glTF .glb, BVH, .npy, a PNG of
// the playhead's frame or a GIF, at 20/24/30/60 fps, written in the background.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <filesystem>

#include "ui/studio_ui.h"

namespace xmogen::ui {

namespace {
const char* const kFormats[] = {".glb", ".bvh", ".npy", ".png", ".gif"};
const int kFpsChoices[] = {20, 24, 30, 60};
}  // namespace

const char* StudioUi::exportFormat() const { return kFormats[export_format_]; }

void StudioUi::exportPanel() {
  beginPanel("Export", layout_.exporter);
  if (ImGui::Combo("format", &export_format_,
                   "glTF .glb\0BVH .bvh\0joints .npy\0PNG frame\0GIF\0")) {
    export_path_ =
        std::filesystem::path(export_path_).replace_extension(kFormats[export_format_]).string();
  }
  ImGui::Combo("fps", &export_fps_,
               "20\0"
               "24\0"
               "30\0"
               "60\0");
  const Take* take = controller_.selectedTake();
  const auto& mask = controller_.project().mask;
  const bool has_range = take && mask && mask->take == take->id;
  if (!has_range) export_selection_only_ = false;
  if (!has_range) ImGui::BeginDisabled();
  ImGui::Checkbox("masked range only", &export_selection_only_);
  if (!has_range) ImGui::EndDisabled();
  if (export_format_ == 0) {
    ImGui::Checkbox("bone mesh", &export_bone_mesh_);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(
          "A mesh of the bones skinned to the armature, which viewers that draw only meshes "
          "(three.js, game engines) show; off: the armature alone");
  }
  ImGui::InputText("file", &export_path_);
  if (!take) ImGui::BeginDisabled();
  if (ImGui::Button("Export", {-1, 0})) {
    std::optional<FrameSpan> range;
    if (export_selection_only_ && has_range) range = FrameSpan{mask->begin, mask->end};
    double fps = kFpsChoices[export_fps_];
    if (export_format_ == 4 && fps > 50) fps = 30;  // GIF delays are whole centiseconds
    controller_.exportTake(take->id, export_path_, fps, range, export_bone_mesh_);
  }
  if (!take) ImGui::EndDisabled();
  ImGui::End();
}

void StudioUi::statusBar() {
  beginPanel("##status", layout_.status,
             ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar);
  const auto& messages = controller_.messages();
  const bool dirty = controller_.unsaved();
  ImGui::Text("%s%s  |", controller_.projectPath().filename().string().c_str(), dirty ? " *" : "");
  ImGui::SameLine();
  // A failure reads in red until the next message: a save that did not happen must be seen.
  if (!messages.empty() && controller_.messageIsError(messages.size() - 1))
    ImGui::TextColored({0.95f, 0.35f, 0.3f, 1}, "%s", messages.back().c_str());
  else
    ImGui::TextUnformatted(messages.empty() ? "ready" : messages.back().c_str());
  ImGui::End();
}

}  // namespace xmogen::ui
