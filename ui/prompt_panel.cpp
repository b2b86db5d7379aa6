// The Prompt panel: what to generate and the Generate / Cancel controls.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ui/panel_layout.h"
#include "ui/studio_ui.h"

namespace xmogen::ui {

void StudioUi::promptPanel() {
  beginPanel("Prompt", layout_.prompt);
  // EnterReturnsTrue on a multi-line field: Enter types a new line, Ctrl+Enter returns true
  // (and adds no line). That is the field's own binding for Generate; the global shortcuts
  // stay off while any text field has focus.
  const bool ctrl_enter =
      ImGui::InputTextMultiline("##prompt", &request_.prompt, {-1, ImGui::GetTextLineHeight() * 4},
                                ImGuiInputTextFlags_EnterReturnsTrue);
  if (request_.prompt.empty() && !ImGui::IsItemActive()) {
    const ImVec2 at = ImGui::GetItemRectMin();
    ImGui::GetWindowDrawList()->AddText({at.x + 6, at.y + 4},
                                        ImGui::GetColorU32(ImGuiCol_TextDisabled),
                                        "a tiger walks forward then turns left");
  }
  const MotionService* service = controller_.service();
  const int lo = service ? service->minFrames() : 8, hi = service ? service->maxFrames() : 400;
  // 0 is "the length the model predicts from the prompt" (a draft or a script may hold it). A
  // length from a file is shown as it is and only changed when the slider is moved, so opening
  // a project changes nothing in it.
  bool predicted = request_.frames == 0;
  if (ImGui::Checkbox("auto", &predicted)) request_.frames = predicted ? 0 : std::clamp(80, lo, hi);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("The length the model predicts from the prompt");
  ImGui::SameLine();
  if (predicted) ImGui::BeginDisabled();
  int frames = predicted ? std::clamp(80, lo, hi) : request_.frames;
  if (ImGui::SliderInt("frames", &frames, lo, hi, "%d", ImGuiSliderFlags_AlwaysClamp))
    request_.frames = std::clamp(frames - frames % 4, lo, hi);  // whole tokens
  if (predicted) ImGui::EndDisabled();
  ImGui::SameLine();
  if (predicted)
    ImGui::TextDisabled("from the prompt");
  else
    ImGui::TextDisabled("%.2f s", request_.frames / static_cast<double>(kFps));
  int seed = static_cast<int>(request_.seed);
  if (ImGui::InputInt("seed", &seed)) request_.seed = static_cast<uint64_t>(std::max(0, seed));
  ImGui::SameLine();
  if (ImGui::Button("Reroll")) request_.seed = (request_.seed * 2654435761u + 97) % 100000;
  float guidance = static_cast<float>(request_.guidance);
  // Ctrl+click types a value: clamped to the slider's range (a typed "nan" is refused), since a
  // draft the project file refuses would stop every save and autosave.
  if (ImGui::SliderFloat("guidance", &guidance, 1.0f, 6.0f, "%.1f", ImGuiSliderFlags_AlwaysClamp) &&
      std::isfinite(guidance))
    request_.guidance = guidance;
  int quality = request_.quality == QualityPreset::kDraft ? 0 : 1;
  ImGui::Combo("quality", &quality, "Draft (fast)\0Final\0");
  request_.quality = quality == 0 ? QualityPreset::kDraft : QualityPreset::kFinal;
  ImGui::SliderInt("variants", &request_.variants, 1, 4, "%d", ImGuiSliderFlags_AlwaysClamp);
  const Take* take = controller_.selectedTake();
  const bool has_skeleton = take && !take->species.empty();
  if (!has_skeleton) ImGui::BeginDisabled();
  if (ImGui::SmallButton("take's skeleton")) useTakeSkeleton();
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "Generate on the selected take's species and bones (e.g. Invent's, in a "
        "reopened project)");
  if (!has_skeleton) ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::TextDisabled("%s%s%s", request_.species.c_str(), request_.bones ? ", " : "",
                      request_.bones ? bones_source_.c_str() : "");

  const bool busy = controller_.busy();
  if (busy) ImGui::BeginDisabled();
  const bool clicked = ImGui::Button("Generate  (Ctrl+Enter)", {-1, 0});
  if (busy) ImGui::EndDisabled();
  if ((clicked || ctrl_enter) && !busy) controller_.generate(request_);
  if (busy) {
    char label[96];
    std::snprintf(label, sizeof label, "%s %.0f%%", controller_.jobLabel().c_str(),
                  100 * controller_.jobProgress());
    ImGui::ProgressBar(controller_.jobProgress(), {-80, 0}, label);
    // Only a generation stops part-way (at its next iteration); the other jobs run to the end.
    if (controller_.jobLabel() == "generate") {
      ImGui::SameLine();
      if (ImGui::Button("Cancel")) controller_.cancelJob();
    }
  }
  if (!controller_.hasModel()) ImGui::TextColored({1, 0.5f, 0.3f, 1}, "no model loaded");
  ImGui::End();
}

}  // namespace xmogen::ui
