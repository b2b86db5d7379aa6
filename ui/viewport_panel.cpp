// The Viewport panel: a see-through window over the GL drawing (StudioUi::draw), which takes
// the camera gestures (left-drag orbit, right- or middle-drag pan, wheel zoom) and shows what
// is drawn: ghosts, grid, trail, contacts, shadows.
#include <imgui.h>

#include <algorithm>
#include <cmath>

#include "ui/studio_ui.h"

namespace xmogen::ui {

void StudioUi::viewportPanel() {
  beginPanel("Viewport", layout_.viewport,
             ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoScrollbar |
                 ImGuiWindowFlags_NoBringToFrontOnFocus);
  // The viewport is light: its toolbar and caption sit on dark bands to stay readable.
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 top = ImGui::GetCursorScreenPos();
  draw->AddRectFilled({viewport_.x, top.y - 4},
                      {viewport_.x + viewport_.w, top.y + ImGui::GetFrameHeight() + 4},
                      IM_COL32(30, 31, 35, 200));
  draw->AddRectFilled({viewport_.x, viewport_.y + viewport_.h - 32},
                      {viewport_.x + viewport_.w, viewport_.y + viewport_.h},
                      IM_COL32(30, 31, 35, 200));
  bool ghosts = style_.ghosts_before > 0;
  if (ImGui::Checkbox("ghosts", &ghosts))
    style_.ghosts_before = style_.ghosts_after = ghosts ? 1 : 0;
  ImGui::SameLine();
  ImGui::Checkbox("grid", &style_.grid);
  ImGui::SameLine();
  ImGui::Checkbox("trail", &style_.trail);
  ImGui::SameLine();
  ImGui::Checkbox("contacts", &style_.contacts);
  ImGui::SameLine();
  ImGui::Checkbox("shadows", &style_.shadows);
  ImGui::SameLine();
  if (ImGui::Button("Frame")) camera_framed_ = false;

  // The rest of the window takes the mouse.
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  ImGui::InvisibleButton("##camera", {std::max(1.0f, avail.x), std::max(1.0f, avail.y)},
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                             ImGuiButtonFlags_MouseButtonMiddle);
  const ImGuiIO& io = ImGui::GetIO();
  if (ImGui::IsItemActive()) {
    if (ImGui::IsMouseDragging(ImGuiMouseButton_Left) && !io.KeyShift)
      camera_.orbit(io.MouseDelta.x, io.MouseDelta.y);
    else if (ImGui::IsMouseDragging(ImGuiMouseButton_Right) ||
             ImGui::IsMouseDragging(ImGuiMouseButton_Middle) ||
             (ImGui::IsMouseDragging(ImGuiMouseButton_Left) && io.KeyShift))
      camera_.pan(io.MouseDelta.x, io.MouseDelta.y, viewport_.h);
  }
  if (ImGui::IsItemHovered() && io.MouseWheel != 0) camera_.zoom(std::pow(1.15f, io.MouseWheel));
  const StudioController::LivePreview live = controller_.livePreview();
  if (live.clip) {
    ImGui::SetCursorPos({10, viewport_.h - 28});
    ImGui::Text("live preview: iteration %d / %d", live.iteration, live.iterations);
  } else if (const Take* take = controller_.selectedTake()) {
    ImGui::SetCursorPos({10, viewport_.h - 28});
    ImGui::Text("%s  |  frame %d / %d", take->name.c_str(), controller_.playback.frame(),
                take->frames());
  }
  ImGui::End();
}

}  // namespace xmogen::ui
