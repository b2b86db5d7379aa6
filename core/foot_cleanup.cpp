#include "core/foot_cleanup.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/ik.h"
#include "core/zoo_common.h"

namespace xmogen {

namespace {

// One leg: the contact joint held on the ground, the two-bone chain that reaches it, and the
// joint below the chain's end that moves rigidly with it (the toe, or the quadruped hind paw
// below the hock), if any.
struct Leg {
  int root, mid, end;  // two-bone chain root -> mid -> end
  int contact;         // the joint judged and locked
  int carried;         // joint rigidly attached below `end` (-1 = none); for hind paws the
                       // contact itself sits below `end`
};

std::vector<Leg> legsOf(BodyPlan plan) {
  if (plan == BodyPlan::kBiped)
    return {{kLeftHip, kLeftKnee, kLeftAnkle, kLeftAnkle, kLeftFoot},
            {kRightHip, kRightKnee, kRightAnkle, kRightAnkle, kRightFoot}};
  return {{kLeftHip, kLeftKnee, kLeftAnkle, kLeftFoot, kLeftFoot},
          {kRightHip, kRightKnee, kRightAnkle, kRightFoot, kRightFoot},
          {kLeftShoulder, kLeftElbow, kLeftWrist, kLeftWrist, -1},
          {kRightShoulder, kRightElbow, kRightWrist, kRightWrist, -1}};
}

struct Segment {
  int first, last;  // inclusive frames
  Vec3 lock;        // where the contact joint is held
};

std::vector<Segment> contactSegments(const MotionClip& clip, int joint,
                                     const FootCleanupOptions& o) {
  double floor_y = std::numeric_limits<double>::infinity();
  for (int t = 0; t < clip.frames; ++t) floor_y = std::min(floor_y, clip.joint(t, joint).y);
  const double max_step = o.contact_speed_mps / kFps;
  std::vector<bool> planted(clip.frames, false);
  for (int t = 0; t < clip.frames; ++t) {
    const Vec3 p = clip.joint(t, joint);
    const Vec3 q = clip.joint(t > 0 ? t - 1 : std::min(1, clip.frames - 1), joint);
    planted[t] = p.y - floor_y < o.contact_height_m && std::hypot(p.x - q.x, p.z - q.z) < max_step;
  }
  std::vector<Segment> out;
  for (int t = 0; t < clip.frames;) {
    if (!planted[t]) {
      ++t;
      continue;
    }
    int e = t;
    while (e + 1 < clip.frames && planted[e + 1]) ++e;
    if (e - t + 1 >= o.min_contact_frames) {
      Vec3 sum{};
      for (int k = t; k <= e; ++k) sum += clip.joint(k, joint);
      out.push_back({t, e, sum / (e - t + 1)});
    }
    t = e + 1;
  }
  return out;
}

// Weight of the lock at frame t: 1 inside the segment, easing to 0 over `blend` frames outside.
double lockWeight(const Segment& s, int t, int blend) {
  if (t >= s.first && t <= s.last) return 1.0;
  const int gap = t < s.first ? s.first - t : t - s.last;
  return gap > blend ? 0.0 : smoothstep(1.0 - double(gap) / (blend + 1));
}

}  // namespace

MotionClip cleanFootContacts(const MotionClip& clip, BodyPlan plan, const FootCleanupOptions& o,
                             FootCleanupReport* report) {
  MotionClip out = clip;
  FootCleanupReport rep;
  for (const Leg& leg : legsOf(plan)) {
    const std::vector<Segment> segments = contactSegments(clip, leg.contact, o);
    rep.contacts += static_cast<int>(segments.size());
    for (int t = 0; t < clip.frames; ++t) {
      // The strongest lock acting on this frame (segments are separated, so at most two overlap
      // in their blend windows; the nearer one wins).
      const Segment* best = nullptr;
      double w = 0;
      for (const Segment& s : segments) {
        const double ws = lockWeight(s, t, o.blend_frames);
        if (ws > w) {
          w = ws;
          best = &s;
        }
      }
      if (!best) continue;
      const Vec3 root = clip.joint(t, leg.root), mid = clip.joint(t, leg.mid),
                 end = clip.joint(t, leg.end), contact = clip.joint(t, leg.contact);
      // Skating is horizontal: only x and z are held, the height stays the clip's own (so a heel
      // rising at toe-off is not pushed into the floor). Inside the contact the foot sits on the
      // lock; outside, the correction it needed at the nearer end of the contact fades out, so a
      // swinging foot keeps its own motion instead of being pulled back.
      const int edge = t < best->first ? best->first : (t > best->last ? best->last : t);
      const Vec3 at_edge = clip.joint(edge, leg.contact);
      const Vec3 correction{best->lock.x - at_edge.x, 0, best->lock.z - at_edge.z};
      const Vec3 contact_target = contact + correction * w;
      // The chain end keeps its offset to the contact joint (the hind metatarsus), so its target
      // moves with the contact.
      const Vec3 end_target = end + (contact_target - contact);
      // Bend in the original plane: the pole is the knee's offset from the hip-ankle line.
      const Vec3 axis = (end - root).normalized();
      const Vec3 pole = (mid - root) - axis * dot(mid - root, axis);
      const TwoBoneResult r = solveTwoBone(root, (mid - root).norm(), (end - mid).norm(),
                                           end_target, pole.norm() > 1e-9 ? pole : Vec3{0, 0, 1});
      const Vec3 shift = r.end - end;
      out.setJoint(t, leg.mid, r.mid);
      out.setJoint(t, leg.end, r.end);
      if (leg.carried >= 0 && leg.carried != leg.end)
        out.setJoint(t, leg.carried, clip.joint(t, leg.carried) + shift);
      rep.max_foot_shift_m = std::max(rep.max_foot_shift_m, shift.norm());
    }
  }
  if (report) *report = rep;
  return out;
}

}  // namespace xmogen
