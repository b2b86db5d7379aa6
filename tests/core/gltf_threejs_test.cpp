// The exported .glb played by three.js (tests/tools/threejs_pose.mjs: GLTFLoader, AnimationMixer,
// SkinnedMesh, as a web page plays it): at every keyframe the bones stand on the clip's joints and
// the bone mesh's heads and tips, skinned by three.js, on those joints too (< 1 mm), so the skin's
// bind matrices, the joint indices and the animation agree with the clip in a reader that is not
// ours. Skipped with a WARN where node or the npm three package is absent.
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "core/bone_mesh.h"
#include "core/gltf_export.h"
#include "export_test_clips.h"
#include "run_command.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

fs::path tempDir() {
  const fs::path d = fs::temp_directory_path() / "xmogen_gltf_threejs_test";
  fs::create_directories(d);
  return d;
}

// three.js's reading of `file` at `fps`, or null (and a WARN) where three.js is not installed.
nlohmann::json playInThreejs(const fs::path& file, double fps) {
  if (test::runCommand("node --version").exit_code != 0) {
    WARN("SKIPPED three.js playback: node is not installed (scripts/install-deps.sh installs it)");
    return nullptr;
  }
  const fs::path script = fs::path(XMOGEN_TEST_TOOLS_DIR) / "threejs_pose.mjs";
  const auto r =
      test::runCommand("node " + script.string() + " " + file.string() + " " + std::to_string(fps));
  if (r.exit_code == 2) {
    WARN("SKIPPED three.js playback: " << r.output);
    return nullptr;
  }
  INFO(r.output.substr(0, 2000));
  REQUIRE(r.exit_code == 0);
  return nlohmann::json::parse(r.output);
}

Vec3 vec3Of(const nlohmann::json& xyz, size_t first = 0) {
  return {xyz.at(first).get<double>(), xyz.at(first + 1).get<double>(),
          xyz.at(first + 2).get<double>()};
}

}  // namespace

TEST_CASE("three.js plays the exported .glb with the bones and the bone mesh on the clip's joints",
          "[gltf][export][threejs]") {
  for (const Species* s : test::zooTestSpecies()) {
    INFO(s->id);
    const MotionClip walk = test::zooLikeClip(*s, 41);
    const fs::path file = tempDir() / (s->id + ".glb");
    // At the clip's own rate every keyframe is a source frame, which the file reproduces.
    exportGltf(file, s->plan, {{"walk", walk, kFps}}, {kFps});
    const nlohmann::json three = playInThreejs(file, kFps);
    if (three.is_null()) return;

    const BoneMesh mesh = boneMesh(fitRestSkeleton(s->plan, {&walk}));
    size_t triangles = 0, parts = 0;
    for (const BoneMeshPart& p : mesh.parts) {
      triangles += p.positions.size() / 3;
      parts += p.positions.empty() ? 0 : 1;
    }
    CHECK(three.at("bones") == kNumJoints);
    CHECK(three.at("skinned_meshes") == parts);  // a primitive per body part
    REQUIRE(three.at("animations").size() == 1);
    const nlohmann::json& anim = three.at("animations")[0];
    CHECK(anim.at("name") == "walk");
    REQUIRE(anim.at("frames").size() == size_t(walk.frames));

    double bone_error = 0, apex_error = 0;
    for (int k = 0; k < walk.frames; ++k) {
      const nlohmann::json& frame = anim.at("frames")[k];
      for (int j = 0; j < kNumJoints; ++j)
        bone_error = std::max(
            bone_error, (vec3Of(frame.at("joints").at(jointName(j))) - walk.joint(k, j)).norm());
      // Every triangle has one vertex on a joint: a bone's head (its joint) or its tip (the
      // child's), skinned to the bone's joint.
      REQUIRE(frame.at("apexes").size() == triangles);
      for (const nlohmann::json& apex : frame.at("apexes")) {
        const int j = jointIndex(apex.at(0).get<std::string>());
        REQUIRE(j >= 0);
        apex_error = std::max(apex_error, (vec3Of(apex, 1) - walk.joint(k, j)).norm());
      }
    }
    std::printf("three.js: %-16s %d frames: bones within %.4f mm, bone mesh within %.4f mm\n",
                s->id.c_str(), walk.frames, bone_error * 1000, apex_error * 1000);
    CHECK(bone_error < 1e-3);
    CHECK(apex_error < 1e-3);
  }
}

TEST_CASE("three.js reads an armature-only .glb as bones without a mesh",
          "[gltf][export][threejs]") {
  const Species& s = *test::zooTestSpecies()[0];
  const MotionClip clip = test::zooLikeClip(s, 9);
  const fs::path file = tempDir() / "armature_only.glb";
  GltfExportOptions o;
  o.fps = kFps;
  o.bone_mesh = false;
  exportGltf(file, s.plan, {{"x", clip, kFps}}, o);
  const nlohmann::json three = playInThreejs(file, kFps);
  if (three.is_null()) return;
  CHECK(three.at("bones") == kNumJoints);
  CHECK(three.at("skinned_meshes") == 0);
  REQUIRE(three.at("animations").size() == 1);
  CHECK(three.at("animations")[0].at("frames")[8].at("apexes").empty());
}
