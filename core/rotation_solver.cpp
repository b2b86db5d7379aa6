#include "core/rotation_solver.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/median.h"
#include "core/rotation_fit.h"

namespace xmogen {

namespace {

// Bones shorter than this carry no direction (tail joints of tailless species sit on the pelvis).
constexpr double kMinBoneM = 1e-5;

// Children of every joint, from the topology table.
const std::array<std::vector<int>, kNumJoints>& childrenTable() {
  static const std::array<std::vector<int>, kNumJoints> table = [] {
    std::array<std::vector<int>, kNumJoints> t;
    for (int j = 1; j < kNumJoints; ++j) t[parentOf(j)].push_back(j);
    return t;
  }();
  return table;
}

// Children of `joint` whose bones are long enough to carry a direction.
std::vector<int> activeChildren(const RestSkeleton& rest, int joint) {
  std::vector<int> out;
  for (int c : childrenTable()[joint])
    if (rest.bones[c - 1] > kMinBoneM) out.push_back(c);
  return out;
}

void finishRest(RestSkeleton* rest) {
  rest->positions_m[0] = {};
  for (int j = 1; j < kNumJoints; ++j) {
    rest->offsets_m[j] = rest->directions[j - 1] * rest->bones[j - 1];
    rest->positions_m[j] = rest->positions_m[parentOf(j)] + rest->offsets_m[j];
  }
  double min_y = 0;
  for (const Vec3& p : rest->positions_m) min_y = std::min(min_y, p.y);
  for (Vec3& p : rest->positions_m) p.y -= min_y;
  rest->offsets_m[0] = rest->positions_m[0];
}

// Twist (radians) about unit axis `axis` of a rotation that leaves `axis` fixed.
double twistAbout(const Quat& q, const Vec3& axis) {
  return 2 * std::atan2(dot(Vec3{q.x, q.y, q.z}, axis), q.w);
}

}  // namespace

RestSkeleton restSkeletonOf(BodyPlan plan, const BoneLengths& bones) {
  RestSkeleton rest;
  rest.plan = plan;
  rest.bones = bones;
  rest.directions = restDirections(plan);
  finishRest(&rest);
  return rest;
}

RestSkeleton fitRestSkeleton(BodyPlan plan, const std::vector<const MotionClip*>& clips) {
  std::vector<std::vector<double>> lengths(kNumBones);
  for (const MotionClip* clip : clips)
    for (int t = 0; t < clip->frames; ++t) {
      const auto f = clip->frame(t);
      const BoneLengths b = boneLengthsOf(f.data());
      for (int i = 0; i < kNumBones; ++i) lengths[i].push_back(b[i]);
    }
  if (lengths[0].empty()) throw std::invalid_argument("fitRestSkeleton: no frames");
  BoneLengths bones{};
  for (int i = 0; i < kNumBones; ++i) bones[i] = upperMedian(lengths[i]);
  RestSkeleton rest = restSkeletonOf(plan, bones);

  // Branching joints: average the clip's sibling directions in the parent's fitted frame. Two
  // passes: the second refits each frame against the first pass's configuration.
  for (int joint = 0; joint < kNumJoints; ++joint) {
    const std::vector<int> kids = activeChildren(rest, joint);
    if (kids.size() < 2) continue;
    std::vector<Vec3> from(kids.size()), to(kids.size());
    std::vector<double> w(kids.size());
    for (size_t k = 0; k < kids.size(); ++k) w[k] = bones[kids[k] - 1];
    for (int pass = 0; pass < 2; ++pass) {
      for (size_t k = 0; k < kids.size(); ++k) from[k] = rest.directions[kids[k] - 1];
      std::vector<Vec3> sum(kids.size());
      for (const MotionClip* clip : clips)
        for (int t = 0; t < clip->frames; ++t) {
          for (size_t k = 0; k < kids.size(); ++k)
            to[k] = (clip->joint(t, kids[k]) - clip->joint(t, joint)).normalized();
          Quat g;
          if (!fitRotation(from, to, w, &g)) continue;
          for (size_t k = 0; k < kids.size(); ++k) sum[k] += g.conjugate().rotate(to[k]);
        }
      std::vector<Vec3> mean(kids.size());
      bool ok = true;
      for (size_t k = 0; k < kids.size(); ++k) {
        mean[k] = sum[k].normalized();
        ok = ok && mean[k].norm() > 0.5;
      }
      if (!ok) break;
      // Turn the fitted configuration onto the body plan's directions so that the rest pose
      // faces +Z the way the plan's rest pose does.
      std::vector<Vec3> plan_dirs(kids.size());
      for (size_t k = 0; k < kids.size(); ++k) plan_dirs[k] = restDirections(plan)[kids[k] - 1];
      Quat align;
      if (!fitRotation(mean, plan_dirs, w, &align)) break;
      for (size_t k = 0; k < kids.size(); ++k)
        rest.directions[kids[k] - 1] = align.rotate(mean[k]).normalized();
    }
  }
  finishRest(&rest);
  return rest;
}

JointRotations solveRotations(const MotionClip& clip, const RestSkeleton& rest) {
  JointRotations out;
  out.frames = clip.frames;
  out.root_m.resize(clip.frames);
  out.local.resize(clip.frames);
  std::array<std::vector<int>, kNumJoints> kids;
  for (int j = 0; j < kNumJoints; ++j) kids[j] = activeChildren(rest, j);
  const double relax_max = degToRad(kTwistRelaxDegPerFrame);

  for (int t = 0; t < clip.frames; ++t) {
    const auto p = clip.frame(t);
    out.root_m[t] = p[kPelvis];
    std::array<Quat, kNumJoints> global;
    std::array<Quat, kNumJoints>& local = out.local[t];
    for (int j = 0; j < kNumJoints; ++j) {
      const int parent = parentOf(j);
      const Quat parent_g = parent >= 0 ? global[parent] : Quat{};
      const Quat* previous = t > 0 ? &out.local[t - 1][j] : nullptr;
      Quat q = previous ? *previous : Quat{};
      bool solved = false;
      if (kids[j].size() >= 2) {
        std::vector<Vec3> from, to;
        std::vector<double> w;
        for (int c : kids[j]) {
          const Vec3 d = (p[c] - p[j]).normalized();
          if (d.norm() == 0) continue;
          from.push_back(rest.directions[c - 1]);
          to.push_back(d);
          w.push_back(rest.bones[c - 1]);
        }
        Quat g;
        if (from.size() >= 2 && fitRotation(from, to, w, &g)) {
          q = parent_g.conjugate() * g;
          solved = true;
        } else if (j == kPelvis && !previous) {
          // Degenerate pelvis on the first frame: yaw from the facing direction.
          q = axisRotation(1, facingHeading(p.data()));
        }
      }
      if (!solved && !kids[j].empty()) {
        // The longest child bone defines the swing.
        int c = kids[j][0];
        for (int k : kids[j])
          if (rest.bones[k - 1] > rest.bones[c - 1]) c = k;
        const Vec3 l = parent_g.conjugate().rotate(p[c] - p[j]).normalized();
        if (l.norm() > 0) {
          const Vec3& r = rest.directions[c - 1];
          const Quat swing = Quat::fromTo(r, l);
          if (previous) {
            // Parallel transport, then pull the twist back towards zero.
            Quat carried = Quat::fromTo(previous->rotate(r).normalized(), l) * *previous;
            const double twist = wrapAngle(twistAbout(carried * swing.conjugate(), l));
            const double bend = std::acos(std::clamp(dot(r, l), -1.0, 1.0));
            const double fade = std::clamp((degToRad(150) - bend) / degToRad(30), 0.0, 1.0);
            const double step = std::min(std::abs(twist), relax_max * fade);
            const double kept = twist - std::copysign(step, twist);
            q = Quat::fromAxisAngle(l, kept) * swing;
          } else {
            q = swing;
          }
        }
      }
      q = q.normalized();
      if (previous && q.dot(*previous) < 0) q = -q;
      local[j] = q;
      global[j] = parent_g * q;
    }
  }
  return out;
}

std::array<Vec3, kNumJoints> forwardKinematics(const RestSkeleton& rest,
                                               const std::array<Quat, kNumJoints>& local,
                                               const Vec3& root_m) {
  std::array<Vec3, kNumJoints> p;
  std::array<Quat, kNumJoints> g;
  p[0] = root_m;
  g[0] = local[0];
  for (int j = 1; j < kNumJoints; ++j) {
    const int parent = parentOf(j);
    p[j] = p[parent] + g[parent].rotate(rest.offsets_m[j]);
    g[j] = g[parent] * local[j];
  }
  return p;
}

MotionClip forwardKinematics(const RestSkeleton& rest, const JointRotations& rotations) {
  MotionClip clip(rotations.frames);
  for (int t = 0; t < rotations.frames; ++t)
    clip.setFrame(t, forwardKinematics(rest, rotations.local[t], rotations.root_m[t]));
  return clip;
}

void makeSignContinuous(JointRotations* r) {
  for (int t = 1; t < r->frames; ++t)
    for (int j = 0; j < kNumJoints; ++j)
      if (r->local[t][j].dot(r->local[t - 1][j]) < 0) r->local[t][j] = -r->local[t][j];
}

JointRotations resampleRotations(const JointRotations& in, double src_fps, double dst_fps) {
  if (!(src_fps > 0) || !(dst_fps > 0))
    throw std::invalid_argument("resampleRotations: fps must be > 0");
  JointRotations out;
  if (in.frames == 0) return out;
  const double duration_s = (in.frames - 1) / src_fps;
  out.frames = static_cast<int>(std::floor(duration_s * dst_fps + 1e-9)) + 1;
  out.root_m.resize(out.frames);
  out.local.resize(out.frames);
  for (int f = 0; f < out.frames; ++f) {
    const double src = f * src_fps / dst_fps;
    const int i = std::min(static_cast<int>(std::floor(src + 1e-9)), in.frames - 1);
    const int k = std::min(i + 1, in.frames - 1);
    const double u = std::clamp(src - i, 0.0, 1.0);
    out.root_m[f] = lerp(in.root_m[i], in.root_m[k], u);
    for (int j = 0; j < kNumJoints; ++j)
      out.local[f][j] = slerp(in.local[i][j], in.local[k][j], u).normalized();
  }
  makeSignContinuous(&out);
  return out;
}

}  // namespace xmogen
