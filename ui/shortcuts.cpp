// The keyboard shortcuts (DESIGN §6): Space play/pause, Left/Right step a frame, Shift+Left/Right
// or Home/End to the start/end, Ctrl+Z undo, Ctrl+Shift+Z redo, Ctrl+S save. None fires while a
// text field has focus (io.WantTextInput): typing a space into the prompt types a space. Ctrl+Enter
// (generate) belongs to the prompt field itself (prompt_panel.cpp).
#include <imgui.h>

#include "ui/key_codes.h"
#include "ui/studio_ui.h"

namespace xmogen::ui {

void StudioUi::shortcuts() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  // Nor behind a modal (the recovery prompt): Ctrl+S there would save over the work on offer.
  if (ImGui::IsPopupOpen(nullptr, ImGuiPopupFlags_AnyPopupId)) return;
  const auto pressed = [](int key) { return ImGui::IsKeyPressed(key, true); };
  PlaybackController& playback = controller_.playback;
  // Space does not repeat: held down it would flip play on and off.
  if (ImGui::IsKeyPressed(keys::kSpace, false) && !io.KeyCtrl) playback.togglePlay();
  if (pressed(keys::kLeft)) io.KeyShift ? playback.toStart() : playback.stepFrames(-1);
  if (pressed(keys::kRight)) io.KeyShift ? playback.toEnd() : playback.stepFrames(1);
  if (pressed(keys::kHome)) playback.toStart();
  if (pressed(keys::kEnd)) playback.toEnd();
  if (io.KeyCtrl && ImGui::IsKeyPressed(keys::kZ, false))
    io.KeyShift ? controller_.redo() : controller_.undo();
  if (io.KeyCtrl && ImGui::IsKeyPressed(keys::kS, false)) controller_.save();
}

}  // namespace xmogen::ui
