// The project the studio's end-to-end tests start from: one imported take, the tiger's rest
// pose for 40 frames, status new, with `draft` (none: what an older file holds).
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <utility>

#include "core/project_file.h"
#include "core/species_table.h"

namespace xmogen::test {

inline void writeRestTakeProject(const std::filesystem::path& path,
                                 std::optional<ProjectDraft> draft = std::nullopt) {
  const Species& s = builtinSpecies().at("tiger");
  const auto pose = restPose(s.plan, s.bones);
  auto clip = std::make_shared<MotionClip>(40);
  for (int t = 0; t < 40; ++t)
    for (int j = 0; j < kNumJoints; ++j) clip->setJoint(t, j, pose[j]);
  Project p;
  Take take;
  take.name = "rest";
  take.origin = TakeOrigin::kImported;
  take.species = "tiger";
  take.motion = clip;
  p.selected_take = p.add(std::move(take));
  p.draft = std::move(draft);
  saveProject(path, p);
}

}  // namespace xmogen::test
