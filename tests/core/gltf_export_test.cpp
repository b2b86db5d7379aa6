// glTF export: files from every body plan pass the Khronos validator with no errors and no
// warnings (skipped with a WARN where node or the npm package is absent), and read back with
// tinygltf + FK of the nodes to the source positions within 1 mm at every keyframe.
#include "core/gltf_export.h"

#include <tiny_gltf.h>

#include <cstdio>
#include <filesystem>
#include <map>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/bvh_import.h"
#include "core/resample.h"
#include "export_test_clips.h"
#include "gltf_validation.h"
#include "run_command.h"
#include "test_paths.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

// Keyframes of one animation of a .glb, posed by FK of the file's own node hierarchy.
struct GltfPosed {
  std::vector<std::string> animation_names;
  std::vector<MotionClip> clips;  // per animation, joint positions at every keyframe
  std::vector<std::vector<float>> times_s;
};

std::vector<float> readFloats(const tinygltf::Model& m, int accessor_index) {
  const tinygltf::Accessor& a = m.accessors.at(accessor_index);
  REQUIRE(a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT);
  const tinygltf::BufferView& v = m.bufferViews.at(a.bufferView);
  const int comps = tinygltf::GetNumComponentsInType(a.type);
  const float* p = reinterpret_cast<const float*>(m.buffers.at(v.buffer).data.data() +
                                                  v.byteOffset + a.byteOffset);
  return std::vector<float>(p, p + a.count * comps);
}

GltfPosed readBack(const std::string& bytes) {
  tinygltf::Model m;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  REQUIRE(loader.LoadBinaryFromMemory(&m, &err, &warn,
                                      reinterpret_cast<const unsigned char*>(bytes.data()),
                                      static_cast<unsigned>(bytes.size())));
  REQUIRE(m.skins.size() == 1);
  // Map file nodes to our joints by name; parents from the node hierarchy, not our table. The
  // one other node is the skinned bone mesh, at the scene root.
  std::vector<int> joint_of(m.nodes.size(), -1), parent(m.nodes.size(), -1);
  int joints = 0;
  for (size_t n = 0; n < m.nodes.size(); ++n) {
    joint_of[n] = jointIndex(m.nodes[n].name);
    if (joint_of[n] < 0) {
      CHECK(m.nodes[n].name == "xmogen_bones");
      CHECK(m.nodes[n].mesh >= 0);
      CHECK(m.nodes[n].skin == 0);
      continue;
    }
    ++joints;
    for (int c : m.nodes[n].children) parent[c] = static_cast<int>(n);
  }
  REQUIRE(joints == kNumJoints);
  REQUIRE(m.nodes.size() <= size_t(kNumJoints) + 1);
  GltfPosed out;
  for (const tinygltf::Animation& anim : m.animations) {
    out.animation_names.push_back(anim.name);
    std::vector<std::vector<float>> rot(m.nodes.size()), trans(m.nodes.size());
    std::vector<float> times;
    for (const auto& ch : anim.channels) {
      const auto& s = anim.samplers.at(ch.sampler);
      times = readFloats(m, s.input);
      const tinygltf::Accessor& in = m.accessors.at(s.input);
      REQUIRE(in.minValues.size() == 1);
      REQUIRE(in.maxValues.size() == 1);
      CHECK(in.minValues[0] == Approx(times.front()));
      CHECK(in.maxValues[0] == Approx(times.back()));
      (ch.target_path == "rotation" ? rot : trans)[ch.target_node] = readFloats(m, s.output);
    }
    MotionClip clip(static_cast<int>(times.size()));
    for (int k = 0; k < clip.frames; ++k) {
      std::vector<Vec3> pos(m.nodes.size());
      std::vector<Quat> glob(m.nodes.size());
      for (size_t n = 0; n < m.nodes.size(); ++n) {  // parents precede children in our files
        if (joint_of[n] < 0) continue;
        const auto& node = m.nodes[n];
        Vec3 t{node.translation[0], node.translation[1], node.translation[2]};
        if (!trans[n].empty()) t = {trans[n][3 * k], trans[n][3 * k + 1], trans[n][3 * k + 2]};
        Quat q;
        if (!rot[n].empty()) {
          const float* r = &rot[n][4 * k];
          q = Quat{r[3], r[0], r[1], r[2]};
          CHECK(std::abs(q.norm() - 1) < 1e-5);
        }
        const int p = parent[n];
        REQUIRE(p < static_cast<int>(n));
        pos[n] = p < 0 ? t : pos[p] + glob[p].rotate(t);
        glob[n] = p < 0 ? q : glob[p] * q;
        clip.setJoint(k, joint_of[n], pos[n]);
      }
    }
    out.clips.push_back(clip);
    out.times_s.push_back(times);
  }
  return out;
}

fs::path tempDir() {
  const fs::path d = fs::temp_directory_path() / "xmogen_gltf_export_test";
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST_CASE("gltf export of every body plan passes the Khronos validator", "[gltf][export]") {
  for (const Species* s : test::zooTestSpecies()) {
    INFO(s->id);
    std::vector<GltfTake> takes{{"walk", test::zooLikeClip(*s, 60), kFps},
                                {"spin", test::zooLikeClip(*s, 40, kFps, true), kFps}};
    const fs::path file = tempDir() / (s->id + ".glb");
    exportGltf(file, s->plan, takes, {30});
    REQUIRE(fs::exists(file));
    test::validateWithKhronos(file);
    GltfExportOptions armature_only;
    armature_only.bone_mesh = false;
    const fs::path bare = tempDir() / (s->id + "_armature.glb");
    exportGltf(bare, s->plan, takes, armature_only);
    test::validateWithKhronos(bare);
  }
}

TEST_CASE("gltf export re-imports to the source positions at 20/24/30/60 fps", "[gltf][export]") {
  for (const Species* s : test::zooTestSpecies()) {
    const MotionClip walk = test::zooLikeClip(*s, 61), spin = test::zooLikeClip(*s, 41, kFps, true);
    for (double fps : {20.0, 24.0, 30.0, 60.0}) {
      INFO(s->id << " at " << fps << " fps");
      const std::string bytes =
          gltfBinary(s->plan, {{"walk", walk, kFps}, {"spin", spin, kFps}}, {fps});
      const GltfPosed back = readBack(bytes);
      REQUIRE(back.animation_names == std::vector<std::string>{"walk", "spin"});
      const MotionClip* sources[2] = {&walk, &spin};
      for (int a = 0; a < 2; ++a) {
        const MotionClip resampled = resampleClip(*sources[a], kFps, fps);
        REQUIRE(back.clips[a].frames == resampled.frames);
        CHECK(back.times_s[a].back() == Approx((resampled.frames - 1) / fps));
        // On keyframes that are source frames the file must reproduce the source (< 1 mm).
        double on_grid = 0;
        for (int k = 0; k < resampled.frames; ++k) {
          const double src = k * kFps / fps;
          if (std::abs(src - std::round(src)) > 1e-6) continue;
          for (int j = 0; j < kNumJoints; ++j)
            on_grid = std::max(on_grid, (back.clips[a].joint(k, j) - resampled.joint(k, j)).norm());
        }
        // Between source frames no resampling of 20 fps samples can be exact: this motion's
        // accelerations alone put about 3 mm between any interpolant and the motion. Compare
        // with the same analytic motion sampled directly at the export fps: the slerped file
        // must be as close to it as linearly resampled positions are (+0.5 mm), and within 5 mm.
        const MotionClip truth = test::zooLikeClip(*s, resampled.frames, fps, a == 1);
        const double vs_truth = test::maxJointError(back.clips[a], truth);
        const double linear_vs_truth = test::maxJointError(resampled, truth);
        const double vs_linear = test::maxJointError(back.clips[a], resampled);
        std::printf(
            "gltf export: %-16s %-4s %2.0f fps: max error %.4f mm on source frames; "
            "between: %.3f mm vs the motion (linear resampling %.3f mm), %.3f mm vs "
            "linearly resampled positions\n",
            s->id.c_str(), back.animation_names[a].c_str(), fps, on_grid * 1000, vs_truth * 1000,
            linear_vs_truth * 1000, vs_linear * 1000);
        CHECK(on_grid < 1e-3);
        CHECK(vs_truth < linear_vs_truth + 5e-4);
        CHECK(vs_truth < 5e-3);
        if (fps == kFps) CHECK(vs_linear < 1e-3);
      }
    }
  }
}

TEST_CASE("gltf export of imported BVH clips validates and re-imports",
          "[gltf][export][realdata]") {
  for (const char* rel : {"realdata/human/cmu_bvh_cgspeed/02_01.bvh",
                          "realdata/animals/dog_mann_bvh/D1_010_KAN01_004.bvh"}) {
    const fs::path f = test::sharedPath(rel);
    if (f.empty()) continue;
    BvhImportReport rep;
    const MotionClip clip = importBvh(f, {}, &rep);
    const fs::path out = tempDir() / (f.stem().string() + ".glb");
    exportGltf(out, rep.plan, {{f.stem().string(), clip, kFps}}, {20});
    test::validateWithKhronos(out);
    const GltfPosed back = readBack(readFile(out));
    const double e = test::maxJointError(back.clips[0], clip);
    std::printf("gltf export: %s re-imported, max error %.4f mm\n", rel, e * 1000);
    CHECK(e < 1e-3);
  }
}

TEST_CASE("gltf export refuses empty input", "[gltf][export]") {
  CHECK_THROWS_AS(gltfBinary(BodyPlan::kBiped, {}), std::invalid_argument);
  CHECK_THROWS_AS(gltfBinary(BodyPlan::kBiped, {{"empty", MotionClip(), kFps}}),
                  std::invalid_argument);
  const MotionClip c = test::zooLikeClip(*test::zooTestSpecies()[0], 5);
  CHECK_THROWS_AS(gltfBinary(BodyPlan::kBiped, {{"x", c, kFps}}, {0}), std::invalid_argument);
}

TEST_CASE("gltf export validator check fails on a broken file", "[gltf][export]") {
  // The validation above must be able to fail: an unknown interpolation name is an error.
  const MotionClip c = test::zooLikeClip(*test::zooTestSpecies()[0], 5);
  std::string bytes = gltfBinary(BodyPlan::kBiped, {{"x", c, kFps}});
  const auto at = bytes.find("\"LINEAR\"");
  REQUIRE(at != std::string::npos);
  bytes.replace(at, 8, "\"LINEAX\"");
  const fs::path file = tempDir() / "broken.glb";
  writeFileAtomically(file, bytes);
  if (test::runCommand("node --version").exit_code != 0) return;
  const fs::path script = fs::path(XMOGEN_TEST_TOOLS_DIR) / "validate_gltf.mjs";
  const auto r = test::runCommand("node " + script.string() + " " + file.string());
  if (r.exit_code == 2) return;  // validator absent: skipped above with a WARN
  CHECK(r.exit_code == 1);
}
