// The Species panel: the table's species grouped by body plan (search by name or family), and
// Invent: any animal name -> the CGAE's T-pose in the viewport, reroll, bone-length sliders.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cctype>
#include <vector>

#include "core/bones_file.h"
#include "core/motion_metrics.h"
#include "core/species_table.h"
#include "ui/studio_ui.h"

namespace xmogen::ui {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Bone groups the Invent sliders scale (by child joint of each bone).
struct BoneGroup {
  const char* name;
  std::vector<int> joints;
};
const std::vector<BoneGroup>& boneGroups() {
  static const std::vector<BoneGroup> groups = {
      {"legs", {kLeftKnee, kRightKnee, kLeftAnkle, kRightAnkle, kLeftFoot, kRightFoot}},
      {"arms / forelegs",
       {kLeftShoulder, kRightShoulder, kLeftElbow, kRightElbow, kLeftWrist, kRightWrist}},
      {"spine", {kSpine1, kSpine2, kSpine3}},
      {"neck and head", {kNeck, kHead}},
      {"tail", {kTail1, kTail2, kTail3}},
  };
  return groups;
}

}  // namespace

void StudioUi::useSpeciesPreview() {
  const auto& preview = controller_.speciesPreview();
  if (!preview) return;
  // The skeleton shown, not just its name: a rerolled individual and the sliders' changes are
  // what the user chose, and generation keeps the bones it is given.
  request_.species = preview->species;
  request_.bones = preview->bones;
  bones_source_ = "Invent's bones";
}

bool StudioUi::useTakeSkeleton() {
  const Take* take = controller_.selectedTake();
  if (!take || !take->motion || take->species.empty()) return false;
  // Generation fits the decoded positions to the bones it is given (rigid, to 1e-4 m), so the
  // take's mean lengths are those bones; an imported take's are its capture's.
  // A take can hold any finite positions (an imported file's): bones generation cannot use are
  // refused here, not carried into the draft, which the project file would then refuse to save.
  const BoneLengths bones = meanBoneLengths(*take->motion);
  if (const std::string why = skeletonBonesProblem(bones, "take's bones"); !why.empty()) {
    controller_.sayError("take's skeleton: take " + std::to_string(take->id) + ": " + why);
    return false;
  }
  request_.species = take->species;
  request_.bones = bones;
  bones_source_ = "take " + std::to_string(take->id) + "'s bones";
  return true;
}

// Invent's skeleton to and from a bones file (the format of `xmogen generate --bones`).
void StudioUi::bonesFileControls() {
  ImGui::SetNextItemWidth(-110);
  ImGui::InputTextWithHint("##bonesfile", "bones file (.json)", &bones_path_);
  ImGui::SameLine();
  const bool can_save = controller_.speciesPreview().has_value();
  if (!can_save) ImGui::BeginDisabled();
  if (ImGui::Button("Save")) controller_.savePreviewBones(bones_path_);
  if (!can_save) ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Load")) {
    const std::string species = controller_.loadPreviewBones(bones_path_);
    if (!species.empty()) {
      // The sliders scale from the loaded lengths.
      invent_name_ = species;
      for (float& s : invent_scales_) s = 1;
      controller_.selectTake(0);  // the viewport shows the preview
    }
  }
}

void StudioUi::speciesPanel() {
  beginPanel("Species", layout_.species);
  // Two tabs, so each has the panel's height: the table's list, and Invent with its preview's
  // controls. A preview that appears (Invent, a script, a reopened project's draft) brings its tab
  // to the front.
  const auto& preview = controller_.speciesPreview();
  const std::string preview_species = preview ? preview->species : "";
  const bool bring_invent = !preview_species.empty() && preview_species != tab_preview_species_;
  tab_preview_species_ = preview_species;
  if (ImGui::BeginTabBar("##species_tabs")) {
    if (ImGui::BeginTabItem("Table")) {
      speciesList();
      ImGui::EndTabItem();
    }
    if (ImGui::BeginTabItem("Invent", nullptr, bring_invent ? ImGuiTabItemFlags_SetSelected : 0)) {
      inventTab();
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
  }
  ImGui::End();
}

void StudioUi::speciesList() {
  ImGui::SetNextItemWidth(-1);
  ImGui::InputTextWithHint("##filter", "search species or family", &species_filter_);
  const std::string filter = lower(species_filter_);
  ImGui::BeginChild("list", {0, 0}, true);
  for (BodyPlan plan : {BodyPlan::kBiped, BodyPlan::kQuadruped}) {
    const char* header = plan == BodyPlan::kBiped ? "Bipeds" : "Quadrupeds";
    if (!ImGui::CollapsingHeader(header, ImGuiTreeNodeFlags_DefaultOpen)) continue;
    for (const Species& s : builtinSpecies().all()) {
      if (s.plan != plan) continue;
      if (!filter.empty() &&
          lower(s.id + " " + s.display_name + " " + s.family).find(filter) == std::string::npos)
        continue;
      const std::string label = s.display_name + "  (" + s.family + ")##" + s.id;
      if (ImGui::Selectable(label.c_str(), request_.species == s.id && !request_.bones)) {
        request_.species = s.id;
        request_.bones.reset();  // a table species: its own typical member
        bones_source_.clear();
      }
    }
  }
  ImGui::EndChild();
}

void StudioUi::inventTab() {
  ImGui::TextUnformatted("Any animal name:");
  ImGui::SetNextItemWidth(-70);
  const bool enter =
      ImGui::InputText("##invent", &invent_name_, ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if (ImGui::Button("Invent") || enter) {
    invent_seed_ = 0;
    invent_temperature_ = 0;
    for (float& s : invent_scales_) s = 1;
    controller_.previewSpecies(invent_name_, invent_seed_, invent_temperature_);
    controller_.selectTake(0);  // the viewport shows the preview
  }
  const auto& preview = controller_.speciesPreview();
  if (!controller_.speciesPreviewError().empty()) {
    ImGui::PushTextWrapPos(0);
    ImGui::TextColored({1, 0.55f, 0.35f, 1}, "%s", controller_.speciesPreviewError().c_str());
    ImGui::PopTextWrapPos();
  } else if (preview) {
    ImGui::Text("%s as %s (%s)", preview->species.c_str(), preview->resolved_as.c_str(),
                preview->plan == BodyPlan::kBiped ? "biped" : "quadruped");
  }
  if (preview) {
    if (ImGui::Button("Reroll individual")) {
      ++invent_seed_;
      invent_temperature_ = 0.7;
      for (float& s : invent_scales_) s = 1;
      controller_.previewSpecies(preview->species, invent_seed_, invent_temperature_);
    }
    ImGui::SameLine();
    if (ImGui::Button("Use for generation")) useSpeciesPreview();
    const auto& groups = boneGroups();
    for (size_t g = 0; g < groups.size(); ++g) {
      float scale = invent_scales_[g];
      ImGui::SetNextItemWidth(-120);
      if (ImGui::SliderFloat(groups[g].name, &scale, 0.5f, 2.0f, "x%.2f",
                             ImGuiSliderFlags_AlwaysClamp) &&
          scale > 0) {
        std::vector<int> bones;
        for (int j : groups[g].joints) bones.push_back(j - 1);
        // The slider keeps its value only when the preview took it.
        if (controller_.scalePreviewBones(bones, scale / invent_scales_[g]))
          invent_scales_[g] = scale;
      }
    }
  }
  bonesFileControls();
}

}  // namespace xmogen::ui
