#include "core/foot_cleanup.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/gravity.h"
#include "core/ik.h"
#include "core/motion_metrics.h"
#include "core/zoo_common.h"

namespace xmogen {

namespace {

// groundClip puts this quantile of the frames' lowest foot heights on the floor (see the header).
constexpr double kGroundQuantile = 0.3;

// A swinging foot is kept this many times the contact band (contact_height) above its floor, so
// that rounding and the leg's IK do not leave it on the band's edge.
constexpr double kOffFloorMargin = 1.1;

// One leg: the two-bone chain root -> mid -> end and the contact joint held on the ground: the
// chain's end (a fore paw) or the joint below it that moves rigidly with it (the human toe below
// the ankle, the hind paw below the hock). A human foot is held by its toe: through heel-off the
// toe stays put while the heel rises, so holding the ankle would drag the toe backward.
struct Leg {
  int root, mid, end;
  int contact;
};

std::vector<Leg> legsOf(BodyPlan plan) {
  std::vector<Leg> legs{{kLeftHip, kLeftKnee, kLeftAnkle, kLeftFoot},
                        {kRightHip, kRightKnee, kRightAnkle, kRightFoot}};
  if (plan == BodyPlan::kQuadruped) {
    legs.push_back({kLeftShoulder, kLeftElbow, kLeftWrist, kLeftWrist});
    legs.push_back({kRightShoulder, kRightElbow, kRightWrist, kRightWrist});
  }
  return legs;
}

struct Segment {
  int first, last;  // inclusive frames
  Vec3 lock;        // where the contact joint stands: mean x/z of the segment (y unused: heights
                    // stay the clip's own)
};

double horizontalDistance(const Vec3& a, const Vec3& b) { return std::hypot(a.x - b.x, a.z - b.z); }

// Horizontal speed of `joint` at each frame (m/s): displacement over the frames t-h..t+h,
// clamped at the clip's ends.
std::vector<double> horizontalSpeeds(const MotionClip& clip, int joint, int h) {
  std::vector<double> v(clip.frames, 0.0);
  for (int t = 0; t < clip.frames; ++t) {
    const int a = std::max(0, t - h), b = std::min(clip.frames - 1, t + h);
    if (b > a)
      v[t] = horizontalDistance(clip.joint(b, joint), clip.joint(a, joint)) * kFps / (b - a);
  }
  return v;
}

// Whether the joint is within the contact height of its floor at frame t.
bool nearFloor(const MotionClip& clip, int joint, int t, double floor_y, double scale,
               const FootCleanupOptions& o) {
  return clip.joint(t, joint).y - floor_y < o.contact_height * scale;
}

// Runs of planted frames, runs shorter than `min_run` dropped.
std::vector<std::pair<int, int>> plantedRuns(const std::vector<bool>& planted, int min_run) {
  std::vector<std::pair<int, int>> runs;
  const int n = static_cast<int>(planted.size());
  for (int t = 0; t < n;) {
    if (!planted[t]) {
      ++t;
      continue;
    }
    int e = t;
    while (e + 1 < n && planted[e + 1]) ++e;
    if (e - t + 1 >= min_run) runs.push_back({t, e});
    t = e + 1;
  }
  return runs;
}

std::vector<Segment> contactSegments(const MotionClip& clip, int joint, double floor_y,
                                     double scale, const std::vector<double>& body_speed,
                                     const FootCleanupOptions& o) {
  const std::vector<double> speed = horizontalSpeeds(clip, joint, 1);
  // Hysteresis: a swing starts when the foot moves clearly faster than a stance foot can jitter
  // (swing_speed_share of the body's speed) and lasts until it is back below the stance limit,
  // so a noisy stance is not cut into pieces and a swing is not cut at its slow ends.
  std::vector<bool> planted(clip.frames, false);
  bool swinging = false;
  for (int t = 0; t < clip.frames; ++t) {
    const double stance_limit = std::max(o.still_speed * scale, o.body_speed_share * body_speed[t]);
    const double swing_limit =
        std::max(2.0 * o.still_speed * scale, o.swing_speed_share * body_speed[t]);
    if (swinging ? speed[t] < stance_limit : speed[t] > swing_limit) swinging = !swinging;
    planted[t] = !swinging && nearFloor(clip, joint, t, floor_y, scale, o);
  }
  // Two contacts a few frames apart where the foot did not go anywhere are one contact broken by
  // noise; a small animal's real swing is as short, but it moves the foot.
  std::vector<std::pair<int, int>> runs;
  for (const auto& run : plantedRuns(planted, o.min_contact_frames)) {
    if (!runs.empty() && run.first - runs.back().second - 1 <= o.max_gap_frames &&
        horizontalDistance(clip.joint(run.first, joint), clip.joint(runs.back().second, joint)) <
            o.same_place * scale)
      runs.back().second = run.second;
    else
      runs.push_back(run);
  }
  std::vector<Segment> out;
  for (const auto& [first, last] : runs) {
    double x = 0, z = 0;
    for (int k = first; k <= last; ++k) {
      x += clip.joint(k, joint).x;
      z += clip.joint(k, joint).z;
    }
    const double n = last - first + 1;
    out.push_back({first, last, Vec3{x / n, 0, z / n}});
  }
  return out;
}

// The move of the contact joint at every frame: onto the lock inside a contact; between two
// contacts the move needed at the end of one eases into the move needed at the start of the next
// (the swing keeps its own shape, shifted); before the first and after the last contact the move
// fades out over `blend` frames.
// A move is at most `max_shift` horizontally: where the generated foot drifts farther than that
// from its lock, the leg could only reach by stretching, so the foot is let slide instead.
std::vector<Vec3> contactCorrections(const MotionClip& clip, int joint,
                                     const std::vector<Segment>& segments, int blend,
                                     double max_shift) {
  std::vector<Vec3> c(clip.frames, Vec3{});
  if (segments.empty()) return c;
  auto moveAt = [&](const Segment& s, int t) {
    Vec3 m = s.lock - clip.joint(t, joint);
    // Only sideways: a planted foot keeps its own height (lifted out of the floor below), so a
    // foot still settling when the contact starts is not snapped down, nor a swing pulled down
    // by the interpolation toward it.
    m.y = 0;
    const double h = std::hypot(m.x, m.z);
    if (h > max_shift) {
      m.x *= max_shift / h;
      m.z *= max_shift / h;
    }
    return m;
  };
  for (size_t k = 0; k < segments.size(); ++k) {
    const Segment& s = segments[k];
    for (int t = s.first; t <= s.last; ++t) c[t] = moveAt(s, t);
    if (k + 1 < segments.size()) {
      const Segment& next = segments[k + 1];
      const Vec3 from = moveAt(s, s.last), to = moveAt(next, next.first);
      const int span = next.first - s.last;
      for (int t = s.last + 1; t < next.first; ++t)
        c[t] = from + (to - from) * smoothstep(double(t - s.last) / span);
    }
  }
  const Segment& first = segments.front();
  const Segment& last = segments.back();
  for (int t = first.first - 1; t >= 0 && first.first - t <= blend; --t)
    c[t] = moveAt(first, first.first) * smoothstep(1.0 - double(first.first - t) / (blend + 1));
  for (int t = last.last + 1; t < clip.frames && t - last.last <= blend; ++t)
    c[t] = moveAt(last, last.last) * smoothstep(1.0 - double(t - last.last) / (blend + 1));
  return c;
}

// How high a swing clears the floor mid-step (m) in the gait that the body's speed implies, as
// the zoo's gaits lift (core/zoo_quadruped_gait.cpp, core/zoo_biped_locomotion.cpp): a trot 12%
// of the hip height, a gallop 18%, a human run 20%. Walks (Froude number below the walk -> trot
// or walk -> run transition, gait_facts.md §1) return 0 and keep the cleanup's own swing_lift.
double runningSwingLift(BodyPlan plan, double speed_mps, double hip_height_m) {
  const double h = std::max(hip_height_m, 1e-3);
  const double froude = speed_mps * speed_mps / (kGravityMps2 * h);
  if (plan == BodyPlan::kBiped) return froude < 0.5 ? 0.0 : 0.2 * h;
  if (froude < 0.35) return 0.0;
  return (froude < 2.5 ? 0.12 : 0.18) * h;
}

// The lowest the contact joint may be at every frame: its floor, and between two contacts an arc
// that clears the floor. A generated swing is blurred toward the ground (the model averages over
// the phase of a few-frame swing), so a foot can glide between two footfalls at walking speed a
// centimetre above the floor: that is a dragging foot, however well the footfalls are planted.
// The arc rises and falls steeply (sqrt of a sine), as the zoo's swings and real ones do, to
// `swing_lift` x pelvis height, or the gait's own clearance at a trot, gallop or run
// (runningSwingLift, from the body's mean speed over the swing), for a step of at least
// `full_step` x pelvis height, less for a shorter shuffle. It is only a floor: a foot the model
// lifts higher keeps its own path.
std::vector<double> lowestHeights(const MotionClip& clip, BodyPlan plan, int joint,
                                  const std::vector<Segment>& segments, double floor_y,
                                  double scale, double hip_height,
                                  const std::vector<double>& ground_speed,
                                  const FootCleanupOptions& o) {
  std::vector<double> low(clip.frames, floor_y);
  if (segments.empty()) return low;
  const Segment& first = segments.front();
  const Segment& last = segments.back();
  const int end = clip.frames - 1;
  // The swings: between two contacts, and from the first frame / to the last one when the foot
  // stands on the floor there but not long enough to count as a contact (a clip cut mid-stride).
  const bool swing_from_start = first.first > 1 && nearFloor(clip, joint, 0, floor_y, scale, o);
  const bool swing_to_end = last.last < end - 1 && nearFloor(clip, joint, end, floor_y, scale, o);
  struct Swing {
    int from, to;     // the frames on the floor before and after
    Vec3 start, end;  // where the foot leaves and lands
  };
  std::vector<Swing> swings;
  if (swing_from_start) swings.push_back({0, first.first, clip.joint(0, joint), first.lock});
  for (size_t k = 0; k + 1 < segments.size(); ++k)
    swings.push_back(
        {segments[k].last, segments[k + 1].first, segments[k].lock, segments[k + 1].lock});
  if (swing_to_end) swings.push_back({last.last, end, last.lock, clip.joint(end, joint)});
  // Off the floor from the first frame after lift-off to the last before touch-down: above the
  // band in which a foot counts as standing (contact_height, the skating metric's band too). The
  // arc alone starts low (its first frame of a walk's 6-frame swing is at 0.7 x its height, less
  // for a short step), and there the foot already moves at swing speed: a foot in the band that
  // moves is a foot that slides, however well the stances are locked. Quadrupeds only: a walking
  // person's toe skims the floor by 1-2 cm at mid-swing (the minimum toe clearance of gait
  // studies), inside the band, and the zoo's bipeds do the same (their Real rows skate
  // 0.015-0.05 m/s for it), so a biped swing keeps the arc alone.
  const double off_floor =
      plan == BodyPlan::kQuadruped ? kOffFloorMargin * o.contact_height * scale : 0.0;
  for (const Swing& w : swings) {
    const double step = horizontalDistance(w.start, w.end);
    // Faster gaits swing higher (the gait's clearance for the body's speed over the swing).
    double v = 0;
    for (int t = w.from; t <= w.to; ++t) v += ground_speed[t];
    v /= w.to - w.from + 1;
    const double full = std::max(o.swing_lift * scale, runningSwingLift(plan, v, hip_height));
    const double lift = full * std::min(1.0, step / (o.full_step * scale));
    const int span = w.to - w.from;
    for (int t = w.from + 1; t < w.to; ++t)
      low[t] = floor_y +
               std::max(off_floor, lift * std::sqrt(std::sin(kPi * double(t - w.from) / span)));
  }
  // A clip cut mid-swing: the foot arrives from the air before its first contact, or leaves after
  // its last one and is not back on the floor by the end. Those frames are off the floor too.
  if (off_floor == 0) return low;
  if (first.first > 1 && !swing_from_start)
    for (int t = 0; t < first.first; ++t) low[t] = floor_y + off_floor;
  if (last.last < end && !swing_to_end)
    for (int t = last.last + 1; t <= end; ++t) low[t] = floor_y + off_floor;
  return low;
}

// A contact in which the generated foot strays farther from the lock than the lock may move it
// (`max_shift`) cannot be held whole: at a fast gallop the model's stance foot moves at half the
// body's speed or more, and in a long stance it can drift away from where it stood. It is cut down
// to the frames around its slowest one where the foot stays within `max_shift` of its place there,
// locked at that place; the frames cut off join the swings on either side and are lifted with them.
// Real stances at such speeds last 1-3 frames at 20 fps (80-150 ms at a gallop).
void trimUnholdable(const MotionClip& clip, int joint, double max_shift,
                    std::vector<Segment>& segments) {
  const std::vector<double> speed = horizontalSpeeds(clip, joint, 1);
  for (Segment& s : segments) {
    double farthest = 0;  // from the lock: what the leg would have to reach
    for (int t = s.first; t <= s.last; ++t)
      farthest = std::max(farthest, horizontalDistance(clip.joint(t, joint), s.lock));
    if (farthest <= max_shift) continue;
    int slowest = s.first;
    for (int t = s.first; t <= s.last; ++t)
      if (speed[t] < speed[slowest]) slowest = t;
    const Vec3 place = clip.joint(slowest, joint);
    auto holds = [&](int t) {
      return horizontalDistance(clip.joint(t, joint), place) <= max_shift;
    };
    int a = slowest, b = slowest;
    while (a > s.first && holds(a - 1)) --a;
    while (b < s.last && holds(b + 1)) ++b;
    // Neither neighbour can be held: the foot touches down at its slowest frame only. Two frames
    // locked to one place would have the leg let go in between, and the foot skid along the floor
    // at gallop speed.
    s.first = a;
    s.last = b;
    s.lock = Vec3{place.x, 0, place.z};
  }
}

}  // namespace

MotionClip groundClip(const MotionClip& clip, BodyPlan plan, double* shift_m) {
  if (shift_m) *shift_m = 0;
  if (clip.frames < 1) return clip;
  const auto rest = restPose(plan, meanBoneLengths(clip));
  std::vector<double> lowest(clip.frames);
  for (int t = 0; t < clip.frames; ++t) {
    lowest[t] = std::numeric_limits<double>::infinity();
    for (int j : footJoints(plan)) lowest[t] = std::min(lowest[t], clip.joint(t, j).y - rest[j].y);
  }
  const int k = static_cast<int>(kGroundQuantile * (clip.frames - 1));
  std::nth_element(lowest.begin(), lowest.begin() + k, lowest.end());
  const double shift = -lowest[k];
  MotionClip out = clip;
  if (shift == 0 || !std::isfinite(shift)) return out;
  for (int t = 0; t < clip.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j) out.setJoint(t, j, clip.joint(t, j) + Vec3{0, shift, 0});
  if (shift_m) *shift_m = shift;
  return out;
}

MotionClip cleanFootContacts(const MotionClip& input, BodyPlan plan, const FootCleanupOptions& o,
                             FootCleanupReport* report) {
  FootCleanupReport rep;
  if (input.frames < 2) {
    if (report) *report = rep;
    return input;
  }
  const MotionClip clip = o.ground ? groundClip(input, plan, &rep.ground_shift_m) : input;
  MotionClip out = clip;
  // The clip's own body sets the scale and each contact joint's floor (its standing height: 0 for
  // a paw or toe, the ankle's height for a human ankle).
  const auto rest = restPose(plan, meanBoneLengths(clip));
  const double scale = std::max(rest[kPelvis].y, 1e-3);
  const std::vector<double> body_speed = horizontalSpeeds(clip, kPelvis, 2);
  // Smoother, for the gait a swing belongs to.
  const std::vector<double> ground_speed = horizontalSpeeds(clip, kPelvis, 3);
  const std::vector<Leg> legs = legsOf(plan);
  const double hip_height = rest[legs.front().root].y;
  for (const Leg& leg : legs) {
    const double floor_y = rest[leg.contact].y;
    const double leg_length =
        (rest[leg.mid] - rest[leg.root]).norm() + (rest[leg.end] - rest[leg.mid]).norm();
    std::vector<Segment> segments =
        contactSegments(clip, leg.contact, floor_y, scale, body_speed, o);
    trimUnholdable(clip, leg.contact, o.max_shift * leg_length, segments);
    rep.contacts += static_cast<int>(segments.size());
    const std::vector<Vec3> moves =
        contactCorrections(clip, leg.contact, segments, o.blend_frames, o.max_shift * leg_length);
    const std::vector<double> lowest = lowestHeights(clip, plan, leg.contact, segments, floor_y,
                                                     scale, hip_height, ground_speed, o);
    for (int t = 0; t < clip.frames; ++t) {
      const Vec3 root = clip.joint(t, leg.root), mid = clip.joint(t, leg.mid),
                 end = clip.joint(t, leg.end), contact = clip.joint(t, leg.contact);
      Vec3 contact_target = contact + moves[t];
      // A foot never goes through the floor, and clears it between footfalls.
      contact_target.y = std::max(contact_target.y, lowest[t]);
      if ((contact_target - contact).norm() < 1e-7) continue;
      // The chain end keeps its offset to the contact joint (the hind metatarsus), so its target
      // moves with the contact.
      const Vec3 end_target = end + (contact_target - contact);
      // Bend in the original plane: the pole is the knee's offset from the hip-ankle line.
      const Vec3 axis = (end - root).normalized();
      const Vec3 pole = (mid - root) - axis * dot(mid - root, axis);
      const TwoBoneResult r = solveTwoBone(root, (mid - root).norm(), (end - mid).norm(),
                                           end_target, pole.norm() > 1e-9 ? pole : Vec3{0, 0, 1});
      rep.unreachable_frames += !r.reached;
      const Vec3 shift = r.end - end;
      out.setJoint(t, leg.mid, r.mid);
      out.setJoint(t, leg.end, r.end);
      if (leg.contact != leg.end) out.setJoint(t, leg.contact, contact + shift);
      rep.max_foot_shift_m = std::max(rep.max_foot_shift_m, shift.norm());
    }
  }
  if (report) *report = rep;
  return out;
}

}  // namespace xmogen
