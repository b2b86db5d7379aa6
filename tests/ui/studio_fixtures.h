// Shared by the studio tests: the shipped model opened once per process, a project of known
// takes that needs no model, and a headless studio over a controller.
#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <thread>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/project_file.h"
#include "core/species_table.h"
#include "test_paths.h"
#include "ui/headless_host.h"
#include "ui/motion_service.h"
#include "ui/studio_controller.h"

namespace xmogen::test {

inline std::filesystem::path shippedModel() {
  return std::filesystem::path(XMOGEN_RESOURCE_DIR) / "models" / "default";
}

inline std::unique_ptr<ui::MotionService> openShippedModel() {
  return ui::MotionService::open(shippedModel(), 1);
}

// The shipped model with another sampler guidance in its config: `dir` gets links to the
// shipped weights and a manifest whose config.sample.guidance is `guidance`. For the tests that
// check the studio follows the bundle's settings rather than a constant of its own.
inline std::unique_ptr<ui::MotionService> openShippedModelWithGuidance(
    const std::filesystem::path& dir, double guidance) {
  std::filesystem::create_directories(dir);
  for (const auto& e : std::filesystem::directory_iterator(shippedModel()))
    if (e.path().filename() != "manifest.json")
      std::filesystem::create_symlink(e.path(), dir / e.path().filename());
  nlohmann::json manifest = nlohmann::json::parse(readFile(shippedModel() / "manifest.json"));
  manifest["config"]["sample"]["guidance"] = guidance;
  writeFileAtomically(dir / "manifest.json", manifest.dump(1));
  return ui::MotionService::open(dir, 1);
}

// A take of the tiger's rest pose gliding forward, `frames` long.
inline Take restTake(const std::string& name, int frames, int track = 0) {
  const Species& s = builtinSpecies().at("tiger");
  const auto pose = restPose(s.plan, s.bones);
  auto clip = std::make_shared<MotionClip>(frames);
  for (int t = 0; t < frames; ++t)
    for (int j = 0; j < kNumJoints; ++j) clip->setJoint(t, j, pose[j] + Vec3{0, 0, 0.02 * t});
  Take take;
  take.name = name;
  take.origin = TakeOrigin::kImported;
  take.species = "tiger";
  take.track = track;
  take.motion = clip;
  return take;
}

// A project file with `count` takes of `frames` frames (the first selected) in `dir`.
inline std::filesystem::path writeProjectOf(const std::filesystem::path& dir, int count,
                                            int frames = 60) {
  Project p;
  for (int k = 0; k < count; ++k) p.add(restTake("take " + std::to_string(k + 1), frames, k));
  p.selected_take = 1;
  std::filesystem::create_directories(dir);
  const auto path = dir / "project.json";
  saveProject(path, p);
  // An autosave is offered only when its file time is later than the project's: keep the
  // tests' autosaves from landing in the same timestamp tick.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return path;
}

// What a studio that crashed leaves: take 1 set to `status`, autosaved, the project unsaved.
inline void crashWithAutosave(const std::filesystem::path& project, TakeStatus status) {
  ui::StudioController crashed(nullptr, project);
  crashed.open(project);
  crashed.setStatus(1, status);
  crashed.autosaveNow();
}

}  // namespace xmogen::test
