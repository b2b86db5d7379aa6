// Joint-name tables for rigs users bring (Mixamo, Daz, Second Life) and user JSON mappings, on
// BVH files written here from our own rest pose with the rig's names.
#include "core/bvh_mapping.h"

#include <filesystem>
#include <functional>
#include <map>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/bvh_import.h"
#include "core/species_table.h"

using namespace xmogen;

namespace {

// A BVH of our skeleton's biped rest pose (centimetres, y-up, facing +Z) with joints renamed by
// `names` (our joint -> rig name; joints without a name are left out, their children attach to
// the nearest named ancestor). Two frames: the second moves the root 10 cm forward.
std::string rigBvh(const std::map<int, std::string>& names, int extra_legs = 0) {
  const Species& man = builtinSpecies().at("human_adult_man");
  const auto rest = restPose(BodyPlan::kBiped, man.bones);
  std::function<void(int, int, int, std::string&)> write = [&](int joint, int named_parent,
                                                               int depth, std::string& out) {
    const std::string pad(depth * 2, ' ');
    const Vec3 off = named_parent < 0 ? Vec3{} : (rest[joint] - rest[named_parent]) * 100.0;
    out += pad + (named_parent < 0 ? "ROOT " : "JOINT ") + names.at(joint) + "\n" + pad + "{\n";
    out += pad + "  OFFSET " + std::to_string(off.x) + " " + std::to_string(off.y) + " " +
           std::to_string(off.z) + "\n";
    out += pad + (named_parent < 0 ? "  CHANNELS 6 Xposition Yposition Zposition Zrotation "
                                     "Xrotation Yrotation\n"
                                   : "  CHANNELS 3 Zrotation Xrotation Yrotation\n");
    bool has_child = false;
    // Children in our table whose nearest named ancestor is `joint`.
    std::function<void(int)> visit = [&](int j) {
      for (int c = 1; c < kNumJoints; ++c) {
        if (parentOf(c) != j) continue;
        if (names.count(c)) {
          write(c, joint, depth + 1, out);
          has_child = true;
        } else {
          visit(c);
        }
      }
    };
    visit(joint);
    if (joint == kPelvis) {
      for (int k = 0; k < extra_legs; ++k) {  // spider legs straight down to the floor
        out += pad + "  JOINT ExtraLeg" + std::to_string(k) + "\n" + pad + "  {\n" + pad +
               "    OFFSET " + std::to_string(30.0 * (k - 1.5)) + " 0 " +
               std::to_string(40.0 + 10 * k) + "\n" + pad +
               "    CHANNELS 3 Zrotation Xrotation Yrotation\n" + pad + "    End Site\n" + pad +
               "    {\n" + pad + "      OFFSET 0 " + std::to_string(-100.0 * rest[kPelvis].y) +
               " 0\n" + pad + "    }\n" + pad + "  }\n";
      }
    }
    if (!has_child)
      out += pad + "  End Site\n" + pad + "  {\n" + pad + "    OFFSET 0 -1 0\n" + pad + "  }\n";
    out += pad + "}\n";
  };
  std::string out = "HIERARCHY\n";
  write(kPelvis, -1, 0, out);
  int channels = 6;
  for (int j = 1; j < kNumJoints; ++j) channels += names.count(j) ? 3 : 0;
  channels += 3 * extra_legs;
  const double y = rest[kPelvis].y * 100;
  out += "MOTION\nFrames: 2\nFrame Time: 0.05\n";
  for (int f = 0; f < 2; ++f) {
    out += "0 " + std::to_string(y) + " " + std::to_string(10.0 * f);
    for (int c = 3; c < channels; ++c) out += " 0";
    out += "\n";
  }
  return out;
}

std::map<int, std::string> withPrefix(const std::string& prefix,
                                      const std::map<int, std::string>& names) {
  std::map<int, std::string> out;
  for (const auto& [j, n] : names) out[j] = prefix + n;
  return out;
}

const std::map<int, std::string> kMixamoNames{{kPelvis, "Hips"},
                                              {kLeftHip, "LeftUpLeg"},
                                              {kRightHip, "RightUpLeg"},
                                              {kSpine1, "Spine"},
                                              {kLeftKnee, "LeftLeg"},
                                              {kRightKnee, "RightLeg"},
                                              {kSpine2, "Spine1"},
                                              {kLeftAnkle, "LeftFoot"},
                                              {kRightAnkle, "RightFoot"},
                                              {kSpine3, "Spine2"},
                                              {kLeftFoot, "LeftToeBase"},
                                              {kRightFoot, "RightToeBase"},
                                              {kNeck, "Neck"},
                                              {kLeftCollar, "LeftShoulder"},
                                              {kRightCollar, "RightShoulder"},
                                              {kHead, "Head"},
                                              {kLeftShoulder, "LeftArm"},
                                              {kRightShoulder, "RightArm"},
                                              {kLeftElbow, "LeftForeArm"},
                                              {kRightElbow, "RightForeArm"},
                                              {kLeftWrist, "LeftHand"},
                                              {kRightWrist, "RightHand"}};

// Imports `text` and returns the largest distance of frame 0 from our rest pose (both with the
// pelvis over the origin and the floor at 0), and the table used.
double restError(const std::string& text, const RigMapping* mapping, std::string* table) {
  const BvhFile bvh = parseBvh(text, "rig.bvh");
  BvhImportOptions opt;
  opt.mapping = mapping;
  BvhImportReport rep;
  const MotionClip c = importBvh(bvh, "rig.bvh", opt, &rep);
  *table = rep.table;
  const Species& man = builtinSpecies().at("human_adult_man");
  const auto rest = restPose(BodyPlan::kBiped, man.bones);
  double worst = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    const Vec3 want{rest[j].x, rest[j].y, rest[j].z};
    worst = std::max(worst, (c.joint(0, j) - want).norm());
  }
  CHECK(rep.metres_per_unit == 0.01);              // centimetres detected from the leg length
  CHECK(c.joint(c.frames - 1, kPelvis).z > 0.05);  // walked forward
  return worst;
}

}  // namespace

TEST_CASE("bvh mapping: Mixamo rig (mixamorig: namespace) maps by name", "[bvh]") {
  std::string table;
  const double e = restError(rigBvh(withPrefix("mixamorig:", kMixamoNames)), nullptr, &table);
  CHECK(table == "mixamo");
  CHECK(e < 1e-4);
}

TEST_CASE("bvh mapping: Daz rig without toes and collars fills them by rule", "[bvh]") {
  std::map<int, std::string> daz{{kPelvis, "hip"},
                                 {kLeftHip, "lThigh"},
                                 {kRightHip, "rThigh"},
                                 {kSpine1, "abdomen"},
                                 {kLeftKnee, "lShin"},
                                 {kRightKnee, "rShin"},
                                 {kLeftAnkle, "lFoot"},
                                 {kRightAnkle, "rFoot"},
                                 {kSpine3, "chest"},
                                 {kNeck, "neck"},
                                 {kHead, "head"},
                                 {kLeftShoulder, "lShldr"},
                                 {kRightShoulder, "rShldr"},
                                 {kLeftElbow, "lForeArm"},
                                 {kRightElbow, "rForeArm"},
                                 {kLeftWrist, "lHand"},
                                 {kRightWrist, "rHand"}};
  const BvhFile bvh = parseBvh(rigBvh(daz), "daz.bvh");
  const ResolvedMapping m = resolveRigMapping(bvh, "daz.bvh");
  CHECK(m.table->name == "daz_second_life");
  const MotionClip c = importBvh(bvh, "daz.bvh", {}, nullptr);
  // spine2 interpolated between spine1 and spine3; the collar between spine3 and the shoulder.
  const auto f = c.frame(0);
  CHECK((f[kSpine2] - (f[kSpine1] + f[kSpine3]) * 0.5).norm() < 1e-3);
  CHECK((f[kLeftCollar] - (f[kSpine3] + f[kLeftShoulder]) * 0.5).norm() < 1e-3);
  // The toe takes the ankle's End Site.
  CHECK((f[kLeftFoot] - f[kLeftAnkle]).norm() > 0);
}

TEST_CASE("bvh mapping: a user JSON mapping for unknown names", "[bvh]") {
  std::map<int, std::string> odd;
  for (const auto& [j, n] : kMixamoNames) odd[j] = "bone_" + std::to_string(j);
  const std::string text = rigBvh(odd);
  // No built-in table knows bone_N: refused, with what is missing and how to fix it.
  try {
    importBvh(parseBvh(text, "odd.bvh"), "odd.bvh", {}, nullptr);
    FAIL("expected a refusal");
  } catch (const std::runtime_error& e) {
    CHECK_THAT(e.what(), Catch::Contains("odd.bvh") && Catch::Contains("--mapping"));
  }
  std::string json = "{\"body_plan\": \"biped\", \"joints\": {";
  for (const auto& [j, n] : odd)
    json += std::string(j ? "," : "") + "\"" + jointName(j) + "\": \"" + n + "\"";
  json += "}}";
  const auto path = std::filesystem::temp_directory_path() / "xmogen_mapping_test.json";
  writeFileAtomically(path, json);
  const RigMapping mine = loadRigMapping(path);
  std::string table;
  CHECK(restError(text, &mine, &table) < 1e-4);
  CHECK(table == path.string());
  // Bad mapping files name the problem.
  writeFileAtomically(path, "{\"joints\": {\"pelvsi\": \"Hips\"}}");
  CHECK_THROWS_WITH(loadRigMapping(path),
                    Catch::Contains("'pelvsi' is not one of our joint names"));
  writeFileAtomically(path, "{\"body_plan\": \"hexapod\", \"joints\": {}}");
  CHECK_THROWS_WITH(loadRigMapping(path), Catch::Contains("'hexapod'"));
  writeFileAtomically(path, "{\"body_plan\": 2, \"joints\": {}}");
  CHECK_THROWS_WITH(loadRigMapping(path),
                    Catch::Contains(path.string()) && Catch::Contains("field 'body_plan' is 2"));
}

TEST_CASE("bvh mapping: a rig with more than four legs is refused", "[bvh]") {
  try {
    importBvh(parseBvh(rigBvh(withPrefix("mixamorig:", kMixamoNames), 4), "spider.bvh"),
              "spider.bvh", {}, nullptr);
    FAIL("expected a refusal");
  } catch (const std::runtime_error& e) {
    CHECK_THAT(e.what(), Catch::Contains("spider.bvh") && Catch::Contains("more than four legs"));
  }
}
