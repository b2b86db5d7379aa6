// The History panel: every generation is a take (with what made it); accept or reject takes;
// undo and redo with the edit they undo named.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <cstdio>

#include "ui/studio_ui.h"

namespace xmogen::ui {

void StudioUi::historyPanel() {
  beginPanel("History", layout_.history);
  // The project file: Save (Ctrl+S) writes it; Open replaces the document (a refused file says
  // why in the status bar and changes nothing).
  if (project_path_field_.empty()) project_path_field_ = controller_.projectPath().string();
  ImGui::SetNextItemWidth(-110);
  ImGui::InputText("##project", &project_path_field_);
  ImGui::SameLine();
  if (ImGui::Button("Save")) {
    // The field is also where a project to open is typed: saving over another file asks first.
    if (controller_.replacesOtherFile(project_path_field_)) {
      replace_target_ = project_path_field_;
      ImGui::OpenPopup("Replace the file?");
    } else {
      controller_.saveAs(project_path_field_);
    }
  }
  ImGui::SameLine();
  if (ImGui::Button("Open")) controller_.open(project_path_field_);
  if (ImGui::BeginPopupModal("Replace the file?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("%s exists and is not this project.", replace_target_.c_str());
    ImGui::Text("Saving replaces what it holds.");
    if (ImGui::Button("Replace")) {
      controller_.saveAs(replace_target_, /*replace_other=*/true);
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
  const ProjectHistory& history = controller_.history();
  // Greyed while a generation runs: its takes land on the state it finds (takeJobPending()).
  const bool waiting = !controller_.takeJobPending().empty();
  const bool can_undo = history.canUndo() && !waiting, can_redo = history.canRedo() && !waiting;
  if (!can_undo) ImGui::BeginDisabled();
  if (ImGui::Button("Undo")) controller_.undo();
  if (!can_undo) ImGui::EndDisabled();
  ImGui::SameLine();
  if (!can_redo) ImGui::BeginDisabled();
  if (ImGui::Button("Redo")) controller_.redo();
  if (!can_redo) ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::TextDisabled("%s", history.canUndo() ? history.undoLabel().c_str() : "");
  ImGui::Separator();
  const Take* selected = controller_.selectedTake();
  ImGui::BeginChild("takes");
  // Newest first: the take just generated is on top.
  const auto& takes = controller_.project().takes;
  for (auto it = takes.rbegin(); it != takes.rend(); ++it) {
    const Take& t = *it;
    ImGui::PushID(t.id);
    char label[160];
    std::snprintf(label, sizeof label, "%d  %s  [%s, %s]", t.id, t.name.c_str(),
                  takeOriginName(t.origin), takeStatusName(t.status));
    if (ImGui::Selectable(label, selected && selected->id == t.id)) controller_.selectTake(t.id);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("%s\nspecies %s, seed %llu, guidance %.1f, %d steps, %d frames",
                        t.prompt.c_str(), t.species.c_str(),
                        static_cast<unsigned long long>(t.seed), t.guidance, t.steps, t.frames());
    if (selected && selected->id == t.id) {
      if (ImGui::SmallButton("Accept")) controller_.setStatus(t.id, TakeStatus::kAccepted);
      ImGui::SameLine();
      if (ImGui::SmallButton("Reject")) controller_.setStatus(t.id, TakeStatus::kRejected);
      ImGui::SameLine();
      if (ImGui::SmallButton("Rename")) {
        rename_field_ = t.name;
        ImGui::OpenPopup("Rename take");
      }
      ImGui::SameLine();
      // Undo brings a deleted take back, so no question is asked.
      if (ImGui::SmallButton("Delete")) controller_.deleteTake(t.id);
      if (ImGui::BeginPopup("Rename take")) {
        ImGui::SetNextItemWidth(240);
        if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
        const bool enter =
            ImGui::InputText("##name", &rename_field_, ImGuiInputTextFlags_EnterReturnsTrue);
        ImGui::SameLine();
        if ((ImGui::Button("OK") || enter) && controller_.renameTake(t.id, rename_field_))
          ImGui::CloseCurrentPopup();
        ImGui::EndPopup();
      }
    }
    ImGui::PopID();
  }
  ImGui::EndChild();
  ImGui::End();
}

}  // namespace xmogen::ui
