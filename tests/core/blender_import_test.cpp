// The exported .glb and .bvh imported by Blender itself (tests/tools/blender_pose.py run by
// `blender -b`, File > Import as an animator does it): at every frame Blender's bones stand on the
// clip's joints (< 1 mm), and the .glb's bone mesh is bound to the armature, every vertex moving
// rigidly with the bone it is bound to, and deformed onto the joints. Skipped with a WARN where
// Blender is not installed (scripts/install-deps.sh installs Debian's).
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/bone_mesh.h"
#include "core/bvh_export.h"
#include "core/gltf_export.h"
#include "export_test_clips.h"
#include "run_command.h"
#include "test_paths.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

// Blender's reading of `file` with the scene at `fps`, or null (and a WARN) without Blender.
nlohmann::json importInBlender(const fs::path& file, double fps) {
  if (test::runCommand("command -v blender").exit_code != 0) {
    WARN("SKIPPED Blender import: blender is not installed (scripts/install-deps.sh installs it)");
    return nullptr;
  }
  const fs::path script = fs::path(XMOGEN_TEST_TOOLS_DIR) / "blender_pose.py";
  const fs::path out = file.string() + ".blender.json";
  fs::remove(out);
  const auto r =
      test::runCommand("blender -b --factory-startup --python " + script.string() + " -- " +
                       file.string() + " " + std::to_string(fps) + " " + out.string());
  INFO(r.output.substr(r.output.size() > 3000 ? r.output.size() - 3000 : 0));
  REQUIRE(r.exit_code == 0);
  REQUIRE(fs::exists(out));
  return nlohmann::json::parse(readFile(out));
}

// The largest distance, over every frame and joint, between Blender's bone heads and the clip.
double worstJointError(const nlohmann::json& blender, const MotionClip& clip) {
  REQUIRE(blender.at("frames").size() == size_t(clip.frames));
  double worst = 0;
  for (int k = 0; k < clip.frames; ++k) {
    const nlohmann::json& joints = blender.at("frames")[k].at("joints");
    for (int j = 0; j < kNumJoints; ++j) {
      const nlohmann::json& p = joints.at(jointName(j));
      const Vec3 at{p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
      worst = std::max(worst, (at - clip.joint(k, j)).norm());
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("Blender imports the .glb: the armature plays the clip, the bone mesh follows it",
          "[gltf][export][blender]") {
  const fs::path dir = test::freshTempPath("blender_glb");
  fs::create_directories(dir);
  for (const Species* s : test::zooTestSpecies()) {
    INFO(s->id);
    const MotionClip walk = test::zooLikeClip(*s, 41);
    const fs::path file = dir / (s->id + ".glb");
    exportGltf(file, s->plan, {{"walk", walk, kFps}}, {kFps});
    const nlohmann::json blender = importInBlender(file, kFps);
    if (blender.is_null()) return;
    CHECK(blender.at("armatures") == 1);
    CHECK(blender.at("bones") == kNumJoints);
    REQUIRE(blender.at("meshes").size() == 1);
    CHECK(blender.at("meshes")[0].at("name") == "xmogen_bones");
    CHECK(blender.at("meshes")[0].at("armature") == "xmogen_skeleton");
    const double bones = worstJointError(blender, walk);
    // Every triangle of the bone mesh has one vertex on a joint (a bone's head or tip).
    size_t triangles = 0;
    for (const BoneMeshPart& p : boneMesh(fitRestSkeleton(s->plan, {&walk})).parts)
      triangles += p.positions.size() / 3;
    double mesh = 0, skin = 0, apex = 0;
    for (const nlohmann::json& frame : blender.at("frames")) {
      for (const auto& [name, gap] : frame.at("mesh_gap").items())
        mesh = std::max(mesh, gap.get<double>());
      skin = std::max(skin, frame.at("skin_error").get<double>());
      CHECK(frame.at("apexes") == triangles);
      apex = std::max(apex, frame.at("apex_error").get<double>());
    }
    std::printf(
        "Blender glb: %-16s %d frames: bones within %.4f mm; bone mesh: every joint's vertex on "
        "its joint within %.4f mm, every vertex with its bone within %.4f mm\n",
        s->id.c_str(), walk.frames, bones * 1000, apex * 1000, skin * 1000);
    CHECK(bones < 1e-3);
    CHECK(mesh < 1e-3);  // a vertex on every joint
    CHECK(apex < 1e-3);  // each bone's head and tip on their joints: bound to the right joint
    CHECK(skin < 1e-3);  // and each vertex moving rigidly with the bone it is bound to
  }
  fs::remove_all(dir);
}

TEST_CASE("Blender imports the .bvh: its bones play the clip", "[bvh][export][blender]") {
  const fs::path dir = test::freshTempPath("blender_bvh");
  fs::create_directories(dir);
  for (const Species* s : test::zooTestSpecies()) {
    INFO(s->id);
    const MotionClip walk = test::zooLikeClip(*s, 41);
    const fs::path file = dir / (s->id + ".bvh");
    BvhExportOptions o;
    o.fps = kFps;
    exportBvh(file, s->plan, walk, kFps, o);
    const nlohmann::json blender = importInBlender(file, kFps);
    if (blender.is_null()) return;
    CHECK(blender.at("armatures") == 1);
    CHECK(blender.at("bones") == kNumJoints);
    const double bones = worstJointError(blender, walk);
    std::printf("Blender bvh: %-16s %d frames: bones within %.4f mm\n", s->id.c_str(), walk.frames,
                bones * 1000);
    CHECK(bones < 1e-3);
  }
  fs::remove_all(dir);
}
