#include "core/bvh_mapping.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"

namespace xmogen {

namespace {

// "mixamorig:LeftArm", "Bip01 L Thigh", "bip01_l_thigh" all compare equal after this.
std::string normalizeName(const std::string& name) {
  std::string s = name.substr(name.rfind(':') == std::string::npos ? 0 : name.rfind(':') + 1);
  for (char& c : s) {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (c == ' ' || c == '-') c = '_';
  }
  return s;
}

using Table = std::vector<std::pair<int, std::vector<std::string>>>;

// Tables list the left side as written; the right side is derived by the rig's own naming rule.
RigMapping makeMapping(std::string name, BodyPlan plan, const Table& rows) {
  RigMapping m;
  m.name = std::move(name);
  m.plan = plan;
  for (const auto& [joint, names] : rows) m.candidates[joint] = names;
  return m;
}

std::vector<RigMapping> buildTables() {
  std::vector<RigMapping> t;
  // CMU as converted by cgspeed (and the Xia et al. style clips on the same skeleton).
  t.push_back(makeMapping("cmu", BodyPlan::kBiped,
                          {{kPelvis, {"Hips"}},
                           {kLeftHip, {"LeftUpLeg"}},
                           {kRightHip, {"RightUpLeg"}},
                           {kSpine1, {"LowerBack"}},
                           {kLeftKnee, {"LeftLeg"}},
                           {kRightKnee, {"RightLeg"}},
                           {kSpine2, {"Spine"}},
                           {kLeftAnkle, {"LeftFoot"}},
                           {kRightAnkle, {"RightFoot"}},
                           {kSpine3, {"Spine1"}},
                           {kLeftFoot, {"LeftToeBase"}},
                           {kRightFoot, {"RightToeBase"}},
                           {kNeck, {"Neck"}},
                           {kLeftCollar, {"LeftShoulder"}},
                           {kRightCollar, {"RightShoulder"}},
                           {kHead, {"Head"}},
                           {kLeftShoulder, {"LeftArm"}},
                           {kRightShoulder, {"RightArm"}},
                           {kLeftElbow, {"LeftForeArm"}},
                           {kRightElbow, {"RightForeArm"}},
                           {kLeftWrist, {"LeftHand"}},
                           {kRightWrist, {"RightHand"}}}));
  // CMU, 3dsMax-friendly release (LeftHip/LeftKnee/Chest/LeftCollar ...).
  t.push_back(makeMapping("cmu_3dsmax", BodyPlan::kBiped,
                          {{kPelvis, {"Hips"}},
                           {kLeftHip, {"LeftHip"}},
                           {kRightHip, {"RightHip"}},
                           {kSpine1, {"lowerback"}},
                           {kLeftKnee, {"LeftKnee"}},
                           {kRightKnee, {"RightKnee"}},
                           {kSpine2, {"Chest"}},
                           {kLeftAnkle, {"LeftAnkle"}},
                           {kRightAnkle, {"RightAnkle"}},
                           {kSpine3, {"Chest2"}},
                           {kLeftFoot, {"LeftToe"}},
                           {kRightFoot, {"RightToe"}},
                           {kNeck, {"lowerneck"}},
                           {kLeftCollar, {"LeftCollar"}},
                           {kRightCollar, {"RightCollar"}},
                           {kHead, {"Head"}},
                           {kLeftShoulder, {"LeftShoulder"}},
                           {kRightShoulder, {"RightShoulder"}},
                           {kLeftElbow, {"LeftElbow"}},
                           {kRightElbow, {"RightElbow"}},
                           {kLeftWrist, {"LeftWrist"}},
                           {kRightWrist, {"RightWrist"}}}));
  // Mixamo (after the "mixamorig:" namespace is stripped).
  t.push_back(makeMapping("mixamo", BodyPlan::kBiped,
                          {{kPelvis, {"Hips"}},
                           {kLeftHip, {"LeftUpLeg"}},
                           {kRightHip, {"RightUpLeg"}},
                           {kSpine1, {"Spine"}},
                           {kLeftKnee, {"LeftLeg"}},
                           {kRightKnee, {"RightLeg"}},
                           {kSpine2, {"Spine1"}},
                           {kLeftAnkle, {"LeftFoot"}},
                           {kRightAnkle, {"RightFoot"}},
                           {kSpine3, {"Spine2"}},
                           {kLeftFoot, {"LeftToeBase"}},
                           {kRightFoot, {"RightToeBase"}},
                           {kNeck, {"Neck"}},
                           {kLeftCollar, {"LeftShoulder"}},
                           {kRightCollar, {"RightShoulder"}},
                           {kHead, {"Head"}},
                           {kLeftShoulder, {"LeftArm"}},
                           {kRightShoulder, {"RightArm"}},
                           {kLeftElbow, {"LeftForeArm"}},
                           {kRightElbow, {"RightForeArm"}},
                           {kLeftWrist, {"LeftHand"}},
                           {kRightWrist, {"RightHand"}}}));
  // Reallusion Character Creator (iClone) rigs.
  t.push_back(makeMapping("character_creator", BodyPlan::kBiped,
                          {{kPelvis, {"CC_Base_Hip", "CC_Base_Pelvis"}},
                           {kLeftHip, {"CC_Base_L_Thigh"}},
                           {kRightHip, {"CC_Base_R_Thigh"}},
                           {kSpine1, {"CC_Base_Waist"}},
                           {kLeftKnee, {"CC_Base_L_Calf"}},
                           {kRightKnee, {"CC_Base_R_Calf"}},
                           {kSpine2, {"CC_Base_Spine01"}},
                           {kLeftAnkle, {"CC_Base_L_Foot"}},
                           {kRightAnkle, {"CC_Base_R_Foot"}},
                           {kSpine3, {"CC_Base_Spine02"}},
                           {kLeftFoot, {"CC_Base_L_ToeBase"}},
                           {kRightFoot, {"CC_Base_R_ToeBase"}},
                           {kNeck, {"CC_Base_NeckTwist01"}},
                           {kLeftCollar, {"CC_Base_L_Clavicle"}},
                           {kRightCollar, {"CC_Base_R_Clavicle"}},
                           {kHead, {"CC_Base_Head"}},
                           {kLeftShoulder, {"CC_Base_L_Upperarm"}},
                           {kRightShoulder, {"CC_Base_R_Upperarm"}},
                           {kLeftElbow, {"CC_Base_L_Forearm"}},
                           {kRightElbow, {"CC_Base_R_Forearm"}},
                           {kLeftWrist, {"CC_Base_L_Hand"}},
                           {kRightWrist, {"CC_Base_R_Hand"}}}));
  // Daz (Genesis and older) and Second Life names.
  t.push_back(makeMapping("daz_second_life", BodyPlan::kBiped,
                          {{kPelvis, {"hip", "pelvis", "mPelvis"}},
                           {kLeftHip, {"lThigh", "lThighBend", "mHipLeft"}},
                           {kRightHip, {"rThigh", "rThighBend", "mHipRight"}},
                           {kSpine1, {"abdomen", "abdomenLower", "mTorso"}},
                           {kLeftKnee, {"lShin", "mKneeLeft"}},
                           {kRightKnee, {"rShin", "mKneeRight"}},
                           {kSpine2, {"abdomen2", "abdomenUpper", "chestLower"}},
                           {kLeftAnkle, {"lFoot", "mAnkleLeft"}},
                           {kRightAnkle, {"rFoot", "mAnkleRight"}},
                           {kSpine3, {"chest", "chestUpper", "mChest"}},
                           {kLeftFoot, {"lToe", "mToeLeft", "mFootLeft"}},
                           {kRightFoot, {"rToe", "mToeRight", "mFootRight"}},
                           {kNeck, {"neck", "neckLower", "mNeck"}},
                           {kLeftCollar, {"lCollar", "mCollarLeft"}},
                           {kRightCollar, {"rCollar", "mCollarRight"}},
                           {kHead, {"head", "mHead"}},
                           {kLeftShoulder, {"lShldr", "lShldrBend", "mShoulderLeft"}},
                           {kRightShoulder, {"rShldr", "rShldrBend", "mShoulderRight"}},
                           {kLeftElbow, {"lForeArm", "lForearmBend", "mElbowLeft"}},
                           {kRightElbow, {"rForeArm", "rForearmBend", "mElbowRight"}},
                           {kLeftWrist, {"lHand", "mWristLeft"}},
                           {kRightWrist, {"rHand", "mWristRight"}}}));
  // The MANN dog (Zhang et al. 2018): legs named like a human's; the foreleg is the arm chain.
  t.push_back(makeMapping("mann_dog", BodyPlan::kQuadruped,
                          {{kPelvis, {"Hips"}},
                           {kLeftHip, {"LeftUpLeg"}},
                           {kRightHip, {"RightUpLeg"}},
                           {kSpine1, {"Spine"}},
                           {kLeftKnee, {"LeftLeg"}},
                           {kRightKnee, {"RightLeg"}},
                           {kLeftAnkle, {"LeftFoot"}},
                           {kRightAnkle, {"RightFoot"}},
                           {kSpine3, {"Spine1"}},
                           {kNeck, {"Neck"}},
                           {kLeftCollar, {"LeftShoulder"}},
                           {kRightCollar, {"RightShoulder"}},
                           {kHead, {"Head"}},
                           {kLeftShoulder, {"LeftArm"}},
                           {kRightShoulder, {"RightArm"}},
                           {kLeftElbow, {"LeftForeArm"}},
                           {kRightElbow, {"RightForeArm"}},
                           {kLeftWrist, {"LeftHand"}},
                           {kRightWrist, {"RightHand"}},
                           {kTail1, {"Tail"}},
                           {kTail2, {"Tail1"}}}));
  // 3ds Max Biped ("Bip01 L Thigh"), used by Truebones animals such as the elephant.
  t.push_back(makeMapping("max_biped_quadruped", BodyPlan::kQuadruped,
                          {{kPelvis, {"Bip01_Pelvis", "Bip01"}},
                           {kLeftHip, {"Bip01_L_Thigh"}},
                           {kRightHip, {"Bip01_R_Thigh"}},
                           {kSpine1, {"Bip01_Spine"}},
                           {kLeftKnee, {"Bip01_L_Calf"}},
                           {kRightKnee, {"Bip01_R_Calf"}},
                           {kSpine2, {"Bip01_Spine1"}},
                           {kLeftAnkle, {"Bip01_L_Foot"}},
                           {kRightAnkle, {"Bip01_R_Foot"}},
                           {kSpine3, {"Bip01_Spine2"}},
                           {kLeftFoot, {"Bip01_L_Toe0"}},
                           {kRightFoot, {"Bip01_R_Toe0"}},
                           {kNeck, {"Bip01_Neck"}},
                           {kLeftCollar, {"Bip01_L_Clavicle"}},
                           {kRightCollar, {"Bip01_R_Clavicle"}},
                           {kHead, {"Bip01_Head"}},
                           {kLeftShoulder, {"Bip01_L_UpperArm"}},
                           {kRightShoulder, {"Bip01_R_UpperArm"}},
                           {kLeftElbow, {"Bip01_L_Forearm"}},
                           {kRightElbow, {"Bip01_R_Forearm"}},
                           {kLeftWrist, {"Bip01_L_Hand"}},
                           {kRightWrist, {"Bip01_R_Hand"}},
                           {kTail1, {"BN_Tail_01", "Bip01_Tail"}},
                           {kTail2, {"BN_Tail_02", "BN_Tail_03", "Bip01_Tail1"}},
                           {kTail3, {"BN_Tail_04", "Bip01_Tail2"}}}));
  return t;
}

int findNormalized(const BvhFile& bvh, const std::string& name) {
  const std::string want = normalizeName(name);
  for (size_t i = 0; i < bvh.joints.size(); ++i)
    if (!bvh.joints[i].end_site && normalizeName(bvh.joints[i].name) == want)
      return static_cast<int>(i);
  return -1;
}

int endSiteOf(const BvhFile& bvh, int joint) {
  if (joint < 0) return -1;
  for (size_t i = 0; i < bvh.joints.size(); ++i)
    if (bvh.joints[i].parent == joint && bvh.joints[i].end_site) return static_cast<int>(i);
  return -1;
}

// A candidate "Name/end" is the End Site below Name (the MANN dog's fore paw on the ground).
int findCandidate(const BvhFile& bvh, const std::string& candidate) {
  const size_t slash = candidate.rfind("/end");
  if (slash != std::string::npos && slash + 4 == candidate.size())
    return endSiteOf(bvh, findNormalized(bvh, candidate.substr(0, slash)));
  return findNormalized(bvh, candidate);
}

ResolvedMapping resolveWith(const BvhFile& bvh, const RigMapping& table) {
  ResolvedMapping r;
  r.table = &table;
  r.source.fill(-1);
  for (int j = 0; j < kNumJoints; ++j) {
    for (const std::string& name : table.candidates[j]) {
      const int i = findCandidate(bvh, name);
      if (i >= 0) {
        r.source[j] = i;
        ++r.matched;
        break;
      }
    }
  }
  // Rules that fill from End Sites.
  for (auto [toe, ankle] : {std::pair{kLeftFoot, kLeftAnkle}, std::pair{kRightFoot, kRightAnkle}})
    if (r.source[toe] < 0) r.source[toe] = endSiteOf(bvh, r.source[ankle]);
  if (r.source[kHead] < 0) r.source[kHead] = endSiteOf(bvh, r.source[kNeck]);
  for (auto [tail, prev] : {std::pair{kTail2, kTail1}, std::pair{kTail3, kTail2}})
    if (r.source[tail] < 0 && r.source[prev] >= 0) r.source[tail] = endSiteOf(bvh, r.source[prev]);
  return r;
}

constexpr int kRequired[] = {kPelvis,     kLeftHip,    kRightHip,     kLeftKnee,      kRightKnee,
                             kLeftAnkle,  kRightAnkle, kLeftShoulder, kRightShoulder, kLeftElbow,
                             kRightElbow, kLeftWrist,  kRightWrist};

}  // namespace

const std::vector<RigMapping>& builtinRigMappings() {
  static const std::vector<RigMapping> tables = buildTables();
  return tables;
}

RigMapping loadRigMapping(const std::filesystem::path& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readFile(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
  }
  RigMapping m;
  m.name = path.string();
  if (!j.is_object() || !j.contains("joints") || !j["joints"].is_object())
    throw std::runtime_error(path.string() +
                             ": expected {\"body_plan\": \"biped\"|\"quadruped\", \"joints\": "
                             "{\"pelvis\": \"Hips\", ...}}");
  if (j.contains("body_plan") && !j["body_plan"].is_string())
    throw std::runtime_error(path.string() + ": field 'body_plan' is " + j["body_plan"].dump() +
                             ", expected \"biped\" or \"quadruped\"");
  const std::string plan = j.value("body_plan", "biped");
  if (!parseBodyPlan(plan, &m.plan))
    throw std::runtime_error(path.string() + ": field 'body_plan' is '" + plan +
                             "', expected biped or quadruped");
  for (const auto& [ours, theirs] : j["joints"].items()) {
    const int joint = jointIndex(ours);
    if (joint < 0)
      throw std::runtime_error(path.string() + ": joints: '" + ours +
                               "' is not one of our joint names (pelvis, left_hip, ... tail3)");
    if (theirs.is_string()) {
      m.candidates[joint] = {theirs.get<std::string>()};
    } else if (theirs.is_array() && std::all_of(theirs.begin(), theirs.end(),
                                                [](const auto& v) { return v.is_string(); })) {
      m.candidates[joint] = theirs.get<std::vector<std::string>>();
    } else {
      throw std::runtime_error(path.string() + ": joints: '" + ours +
                               "' must map to a rig joint name or a list of names");
    }
  }
  return m;
}

ResolvedMapping resolveRigMapping(const BvhFile& bvh, const std::string& source,
                                  const RigMapping* forced) {
  ResolvedMapping best;
  if (forced) {
    best = resolveWith(bvh, *forced);
  } else {
    for (const RigMapping& t : builtinRigMappings()) {
      ResolvedMapping r = resolveWith(bvh, t);
      if (r.matched > best.matched) best = r;
    }
  }
  std::string missing;
  for (int j : kRequired)
    if (best.table == nullptr || best.source[j] < 0)
      missing += std::string(missing.empty() ? "" : ", ") + jointName(j);
  if (!missing.empty()) {
    const bool no_legs =
        best.table == nullptr || best.source[kLeftHip] < 0 || best.source[kLeftKnee] < 0;
    throw std::runtime_error(source + ": cannot map the rig onto the 25-joint skeleton" +
                             (best.table ? " (closest table: " + best.table->name + ")" : "") +
                             ": no joints found for " + missing +
                             (no_legs ? "; no legs found" : "") +
                             ". Pass a joint-name mapping with --mapping FILE.json ({\"joints\": "
                             "{\"pelvis\": \"Hips\", ...}})");
  }
  return best;
}

std::array<Vec3, kNumJoints> mapFrame(const BvhFile& bvh, const ResolvedMapping& m,
                                      const std::vector<Vec3>& g) {
  std::array<Vec3, kNumJoints> p{};
  std::array<bool, kNumJoints> known{};
  for (int j = 0; j < kNumJoints; ++j) {
    if (m.source[j] >= 0) {
      p[j] = g[m.source[j]];
      known[j] = true;
    }
  }
  // Spine chain pelvis -> spine1 -> spine2 -> spine3 -> neck: fill gaps by even interpolation
  // between the nearest known joints; a missing neck sits halfway from the last spine joint to
  // the head.
  if (!known[kNeck]) {
    const int below = known[kSpine3]   ? kSpine3
                      : known[kSpine2] ? kSpine2
                      : known[kSpine1] ? kSpine1
                                       : kPelvis;
    p[kNeck] = known[kHead] ? lerp(p[below], p[kHead], 0.5) : p[below];
    known[kNeck] = true;
  }
  const int chain[5] = {kPelvis, kSpine1, kSpine2, kSpine3, kNeck};
  for (int a = 0; a < 5;) {
    int b = a + 1;
    while (b < 5 && !known[chain[b]]) ++b;
    for (int k = a + 1; k < b; ++k)
      p[chain[k]] = lerp(p[chain[a]], p[chain[b]], double(k - a) / (b - a));
    a = b;
  }
  if (!known[kHead]) p[kHead] = p[kNeck];
  // Collars halfway between spine3 and the shoulder; tails on the pelvis (or the last known tail).
  for (auto [collar, shoulder] :
       {std::pair{kLeftCollar, kLeftShoulder}, std::pair{kRightCollar, kRightShoulder}})
    if (!known[collar]) p[collar] = lerp(p[kSpine3], p[shoulder], 0.5);
  for (int t = kTail1; t <= kTail3; ++t)
    if (!known[t]) p[t] = p[parentOf(t)];
  // Toes without an End Site sit on their ankle.
  for (auto [toe, ankle] : {std::pair{kLeftFoot, kLeftAnkle}, std::pair{kRightFoot, kRightAnkle}})
    if (!known[toe]) p[toe] = p[ankle];
  (void)bvh;
  return p;
}

}  // namespace xmogen
