#include "core/bvh_export.h"

#include <cstdio>
#include <stdexcept>
#include <vector>

#include "core/atomic_file.h"
#include "core/rotation_solver.h"

namespace xmogen {

namespace {

// "ZYX" -> axes {2, 1, 0}; false unless a permutation of X, Y, Z.
bool parseOrder(const std::string& order, int axes[3]) {
  if (order.size() != 3) return false;
  bool seen[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    const char c = static_cast<char>(order[i] & ~0x20);  // upper case
    if (c < 'X' || c > 'Z' || seen[c - 'X']) return false;
    axes[i] = c - 'X';
    seen[axes[i]] = true;
  }
  return true;
}

void appendf(std::string* out, const char* format, double a, double b, double c) {
  char buf[128];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  out->append(buf);
}

bool isLeaf(int joint) {
  for (int c = 1; c < kNumJoints; ++c)
    if (parentOf(c) == joint) return false;
  return true;
}

// Writes the joint and its subtree; appends joints to `order` as they appear in the file, which
// is the order of their channels in every motion line.
void writeJoint(int joint, int depth, const RestSkeleton& rest, double scale,
                const std::string& rotation_channels, std::string* out, std::vector<int>* order) {
  order->push_back(joint);
  const std::string pad(depth, '\t');
  const Vec3 o = joint == kPelvis ? Vec3{} : rest.offsets_m[joint] * scale;
  out->append(pad + (joint == kPelvis ? "ROOT " : "JOINT ") + jointName(joint) + "\n");
  out->append(pad + "{\n");
  appendf(out, (pad + "\tOFFSET %.6f %.6f %.6f\n").c_str(), o.x, o.y, o.z);
  out->append(pad +
              (joint == kPelvis ? "\tCHANNELS 6 Xposition Yposition Zposition " : "\tCHANNELS 3 ") +
              rotation_channels + "\n");
  if (isLeaf(joint)) {
    // Continue the leaf's own bone so that viewers draw it with a length.
    const Vec3 end = rest.directions[joint - 1] * (0.25 * rest.bones[joint - 1] * scale);
    out->append(pad + "\tEnd Site\n" + pad + "\t{\n");
    appendf(out, (pad + "\t\tOFFSET %.6f %.6f %.6f\n").c_str(), end.x, end.y, end.z);
    out->append(pad + "\t}\n");
  }
  for (int c = 1; c < kNumJoints; ++c)
    if (parentOf(c) == joint) writeJoint(c, depth + 1, rest, scale, rotation_channels, out, order);
  out->append(pad + "}\n");
}

}  // namespace

bool parseBvhLengthUnit(const std::string& name, BvhLengthUnit* unit) {
  if (name == "m" || name == "metres" || name == "meters") {
    *unit = BvhLengthUnit::kMetres;
    return true;
  }
  if (name == "cm" || name == "centimetres" || name == "centimeters") {
    *unit = BvhLengthUnit::kCentimetres;
    return true;
  }
  return false;
}

std::string bvhText(BodyPlan plan, const MotionClip& clip, double clip_fps,
                    const BvhExportOptions& options) {
  int axes[3];
  if (!parseOrder(options.rotation_order, axes))
    throw std::invalid_argument("BVH export: rotation order '" + options.rotation_order +
                                "' is not a permutation of X, Y and Z (e.g. ZYX)");
  if (clip.frames < 1) throw std::invalid_argument("BVH export: the clip has no frames");
  if (!(clip_fps > 0) || !(options.fps > 0))
    throw std::invalid_argument("BVH export: fps must be > 0");
  const double scale = options.unit == BvhLengthUnit::kCentimetres ? 100.0 : 1.0;

  const RestSkeleton rest = fitRestSkeleton(plan, {&clip});
  const JointRotations r = resampleRotations(solveRotations(clip, rest), clip_fps, options.fps);

  std::string channels;
  for (int i = 0; i < 3; ++i) channels += std::string(1, char('X' + axes[i])) + "rotation ";
  channels.pop_back();
  std::string out = "HIERARCHY\n";
  std::vector<int> order;
  writeJoint(kPelvis, 0, rest, scale, channels, &out, &order);
  out += "MOTION\nFrames: " + std::to_string(r.frames) + "\n";
  char buf[64];
  std::snprintf(buf, sizeof buf, "Frame Time: %.9f\n", 1.0 / options.fps);
  out += buf;

  std::vector<std::array<double, 3>> previous(kNumJoints);
  for (int t = 0; t < r.frames; ++t) {
    const Vec3 root = r.root_m[t] * scale;
    appendf(&out, "%.6f %.6f %.6f", root.x, root.y, root.z);
    for (int j : order) {
      double rad[3];
      eulerFromQuat(r.local[t][j], axes, rad, t > 0 ? previous[j].data() : nullptr);
      previous[j] = {rad[0], rad[1], rad[2]};
      appendf(&out, " %.6f %.6f %.6f", radToDeg(rad[0]), radToDeg(rad[1]), radToDeg(rad[2]));
    }
    out += "\n";
  }
  return out;
}

bool isBvhRotationOrder(const std::string& order) {
  int axes[3];
  return parseOrder(order, axes);
}

void exportBvh(const std::filesystem::path& path, BodyPlan plan, const MotionClip& clip,
               double clip_fps, const BvhExportOptions& options) {
  writeFileAtomically(path, bvhText(plan, clip, clip_fps, options));
}

RigMapping xmogenRigMapping(BodyPlan plan) {
  RigMapping m;
  m.name = std::string("xmogen_") + std::string(bodyPlanName(plan));
  m.plan = plan;
  for (int j = 0; j < kNumJoints; ++j) m.candidates[j] = {jointName(j)};
  return m;
}

}  // namespace xmogen
