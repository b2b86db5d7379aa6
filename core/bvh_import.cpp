#include "core/bvh_import.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/clip_normalize.h"

namespace xmogen {

namespace {

// Counts separate ground contacts among the rig's leaf joints in a pose (leaves within 5% of
// the rig's extent above its lowest point, merged when closer than 15% of the extent).
int countGroundContacts(const BvhFile& bvh, const std::vector<Vec3>& g, const UpAxis& up_axis) {
  std::vector<bool> has_child(bvh.joints.size(), false);
  for (const BvhJoint& j : bvh.joints)
    if (j.parent >= 0) has_child[j.parent] = true;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  std::vector<Vec3> up(g.size());
  for (size_t i = 0; i < g.size(); ++i) {
    up[i] = toYUp(g[i], up_axis);
    lo = std::min(lo, up[i].y);
    hi = std::max(hi, up[i].y);
  }
  const double extent = std::max(hi - lo, 1e-9);
  std::vector<Vec3> contacts;
  for (size_t i = 0; i < g.size(); ++i) {
    if (has_child[i] || up[i].y - lo > 0.05 * extent) continue;
    const bool near_existing = std::any_of(contacts.begin(), contacts.end(), [&](const Vec3& c) {
      return std::hypot(c.x - up[i].x, c.z - up[i].z) < 0.15 * extent;
    });
    if (!near_existing) contacts.push_back(up[i]);
  }
  return static_cast<int>(contacts.size());
}

}  // namespace

MotionClip importBvh(const std::filesystem::path& path, const BvhImportOptions& options,
                     BvhImportReport* report) {
  return importBvh(readBvh(path), path.string(), options, report);
}

MotionClip importBvh(const BvhFile& bvh, const std::string& source, const BvhImportOptions& opt,
                     BvhImportReport* report) {
  const ResolvedMapping mapping = resolveRigMapping(bvh, source, opt.mapping);
  const BodyPlan plan = mapping.table->plan;

  std::vector<std::vector<Vec3>> frames(bvh.frames);
  for (int f = 0; f < bvh.frames; ++f) {
    const auto p = mapFrame(bvh, mapping, bvhGlobalPositions(bvh, f));
    frames[f].assign(p.begin(), p.end());
  }
  const UpAxis up = detectUpAxis(frames, plan);

  // Legs are counted in the frame where the pelvis stands highest (the subject is most likely
  // standing there, not lying with its head and tail on the ground).
  int standing = 0;
  for (int f = 1; f < bvh.frames; ++f)
    if (toYUp(frames[f][kPelvis], up).y > toYUp(frames[standing][kPelvis], up).y) standing = f;
  const int contacts = countGroundContacts(bvh, bvhGlobalPositions(bvh, standing), up);
  if (contacts > 4)
    throw std::runtime_error(source + ": the rig touches the ground in " +
                             std::to_string(contacts) + " separate places while standing (frame " +
                             std::to_string(standing) +
                             "); bodies with more than four legs are not "
                             "supported");

  ClipNormalizeOptions norm;
  norm.plan = plan;
  norm.source_fps = bvh.fps();
  norm.metres_per_unit = opt.metres_per_unit;
  norm.expected_leg_m = opt.expected_leg_m;
  norm.up = up;
  ClipNormalizeReport normalized;
  MotionClip clip = normalizeClip(std::move(frames), norm, source, &normalized);
  if (report) {
    report->table = mapping.table->name;
    report->plan = plan;
    report->metres_per_unit = normalized.metres_per_unit;
    report->up_axis = up.name();
    report->source_fps = bvh.fps();
    report->source_frames = bvh.frames;
    report->max_rigidify_shift_m = normalized.max_rigidify_shift_m;
  }
  return clip;
}

}  // namespace xmogen
