#include "core/stick_figure_render.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/planted_feet.h"

namespace xmogen {

namespace {

// What a sample shows. Higher ids win ties when a pixel's samples disagree (figure over floor).
enum Material : uint8_t {
  kBackground = 0,
  kGrid,
  kTrail,
  kContact,
  kBoneFirst,                    // + BodyPart
  kJointFirst = kBoneFirst + 4,  // + BodyPart
  kNumMaterials = kJointFirst + 4
};
constexpr int kShades = 4;  // coverage levels 1/4 .. 4/4 of every material but the background

constexpr double kAzimuthRad = 35.0 * kPi / 180.0;
constexpr double kElevationRad = 25.0 * kPi / 180.0;

uint8_t paletteIndex(int material, int level) {
  return material == kBackground ? 0
                                 : static_cast<uint8_t>(1 + (material - 1) * kShades + level - 1);
}

Rgb materialColour(int m) {
  switch (m) {
    case kBackground:
      return {246, 244, 239};
    case kGrid:
      return {196, 197, 200};
    case kTrail:
      return {128, 134, 150};
    case kContact:
      return {40, 160, 90};
    case kBoneFirst + int(BodyPart::kTrunk):
    case kBoneFirst + int(BodyPart::kLeft):
    case kBoneFirst + int(BodyPart::kRight):
    case kBoneFirst + int(BodyPart::kTail):
      return bodyPartRgb(static_cast<BodyPart>(m - kBoneFirst));
    default: {  // joints: their bone colour, darker
      const Rgb c = materialColour(m - 4);
      return {uint8_t(c.r * 6 / 10), uint8_t(c.g * 6 / 10), uint8_t(c.b * 6 / 10)};
    }
  }
}

std::vector<Rgb> buildPalette() {
  std::vector<Rgb> p{materialColour(kBackground)};
  const Rgb bg = p[0];
  for (int m = 1; m < kNumMaterials; ++m) {
    const Rgb c = materialColour(m);
    for (int level = 1; level <= kShades; ++level) {
      auto mix = [&](uint8_t a, uint8_t b) {
        return static_cast<uint8_t>((a * (kShades - level) + b * level + kShades / 2) / kShades);
      };
      p.push_back({mix(bg.r, c.r), mix(bg.g, c.g), mix(bg.b, c.b)});
    }
  }
  return p;
}

// Supersampled canvas of materials; geometry in output pixels.
struct Canvas {
  int ss, width, height;  // samples per pixel, and the sample grid's size
  std::vector<uint8_t>* samples;

  // Sample index range covering output-pixel interval [lo, hi], clamped to [0, n).
  static void range(double lo, double hi, int ss, int n, int* i0, int* i1) {
    *i0 = std::max(0, static_cast<int>(std::floor(lo * ss - 0.5)));
    *i1 = std::min(n - 1, static_cast<int>(std::ceil(hi * ss - 0.5)));
  }

  // Every sample within `r` pixels of segment ab.
  void capsule(double ax, double ay, double bx, double by, double r, uint8_t m) const {
    int x0, x1, y0, y1;
    range(std::min(ax, bx) - r, std::max(ax, bx) + r, ss, width, &x0, &x1);
    range(std::min(ay, by) - r, std::max(ay, by) + r, ss, height, &y0, &y1);
    const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy, r2 = r * r;
    for (int j = y0; j <= y1; ++j) {
      const double py = (j + 0.5) / ss - ay;
      // Only the part of the segment within r rows of this one can reach it: bound the row's
      // x range by it (long diagonal grid lines would otherwise test their whole bounding box).
      double t_lo = 0, t_hi = 1;
      if (std::abs(dy) > 1e-12) {
        const double t1 = (py - r) / dy, t2 = (py + r) / dy;
        t_lo = std::max(0.0, std::min(t1, t2));
        t_hi = std::min(1.0, std::max(t1, t2));
        if (t_lo > t_hi) continue;
      }
      int i0, i1;
      range(ax + std::min(t_lo * dx, t_hi * dx) - r, ax + std::max(t_lo * dx, t_hi * dx) + r, ss,
            width, &i0, &i1);
      i0 = std::max(i0, x0);
      i1 = std::min(i1, x1);
      for (int i = i0; i <= i1; ++i) {
        const double px = (i + 0.5) / ss - ax;
        const double u = len2 > 0 ? std::clamp((px * dx + py * dy) / len2, 0.0, 1.0) : 0.0;
        const double ex = px - u * dx, ey = py - u * dy;
        if (ex * ex + ey * ey <= r2) (*samples)[static_cast<size_t>(j) * width + i] = m;
      }
    }
  }
};

}  // namespace

const std::vector<Rgb>& StickFigureRenderer::palette() {
  static const std::vector<Rgb> p = buildPalette();
  return p;
}

uint8_t StickFigureRenderer::boneIndex(BodyPart part) {
  return paletteIndex(kBoneFirst + int(part), kShades);
}
uint8_t StickFigureRenderer::jointIndex(BodyPart part) {
  return paletteIndex(kJointFirst + int(part), kShades);
}

std::optional<BodyPart> StickFigureRenderer::figurePartOf(uint8_t index) {
  if (index == 0 || index >= palette().size()) return std::nullopt;
  const int m = 1 + (index - 1) / kShades;
  if (m >= kJointFirst) return BodyPart(m - kJointFirst);
  if (m >= kBoneFirst) return BodyPart(m - kBoneFirst);
  return std::nullopt;
}

StickFigureRenderer::StickFigureRenderer(const MotionClip& clip, BodyPlan plan,
                                         const StickFigureOptions& options)
    : clip_(clip), plan_(plan), options_(options) {
  const StickFigureOptions& o = options_;
  if (o.width < 16 || o.width > 4096 || o.height < 16 || o.height > 4096)
    throw std::invalid_argument("stick figure size: " + std::to_string(o.width) + "x" +
                                std::to_string(o.height) + ", expected 16..4096 each");
  if (o.supersample < 1 || o.supersample > 4)
    throw std::invalid_argument("stick figure supersample: " + std::to_string(o.supersample) +
                                ", expected 1..4");
  if (!(o.fps > 0) || o.fps > 1000)
    throw std::invalid_argument("stick figure fps: " + std::to_string(o.fps) +
                                ", expected (0, 1000]");
  if (clip_.frames < 1 || clip_.xyz.size() != static_cast<size_t>(clip_.frames) * kNumJoints * 3)
    throw std::invalid_argument("stick figure clip: " + std::to_string(clip_.frames) +
                                " frames with " + std::to_string(clip_.xyz.size()) +
                                " values, expected at least one frame of 25 x 3");
  for (size_t i = 0; i < clip_.xyz.size(); ++i)
    if (!std::isfinite(clip_.xyz[i]))
      throw std::invalid_argument("stick figure clip: value " + std::to_string(i) +
                                  " is not finite");

  // Camera basis: looking at the subject's front-left from above.
  const Vec3 to_camera{std::sin(kAzimuthRad) * std::cos(kElevationRad), std::sin(kElevationRad),
                       std::cos(kAzimuthRad) * std::cos(kElevationRad)};
  forward_ = -to_camera;
  right_ = cross(forward_, Vec3{0, 1, 0}).normalized();
  up_ = cross(right_, forward_);

  // Fit every joint and its ground point into the image with a margin.
  const double short_side = std::min(o.width, o.height);
  bone_radius_px_ = std::max(1.2, 0.0065 * short_side);
  joint_radius_px_ = 1.5 * bone_radius_px_;
  double r_lo = 1e300, r_hi = -1e300, u_lo = 1e300, u_hi = -1e300;
  double x_lo = 1e300, x_hi = -1e300, z_lo = 1e300, z_hi = -1e300;
  for (int t = 0; t < clip_.frames; ++t)
    for (int j = 0; j < kNumJoints; ++j) {
      const Vec3 p = clip_.joint(t, j);
      for (const Vec3& q : {p, Vec3{p.x, 0, p.z}}) {
        r_lo = std::min(r_lo, dot(q, right_));
        r_hi = std::max(r_hi, dot(q, right_));
        u_lo = std::min(u_lo, dot(q, up_));
        u_hi = std::max(u_hi, dot(q, up_));
      }
      x_lo = std::min(x_lo, p.x);
      x_hi = std::max(x_hi, p.x);
      z_lo = std::min(z_lo, p.z);
      z_hi = std::max(z_hi, p.z);
    }
  const double margin_px = 0.05 * short_side + joint_radius_px_;
  const double min_extent_m = 0.05;  // a single still point still gets a sensible zoom
  scale_px_per_m_ = std::min((o.width - 2 * margin_px) / std::max(r_hi - r_lo, min_extent_m),
                             (o.height - 2 * margin_px) / std::max(u_hi - u_lo, min_extent_m));
  offset_x_ = o.width / 2.0 - scale_px_per_m_ * (r_lo + r_hi) / 2;
  offset_y_ = o.height / 2.0 + scale_px_per_m_ * (u_lo + u_hi) / 2;
  // A long walk makes the subject small: keep bones no thicker than 7 cm then.
  bone_radius_px_ = std::min(bone_radius_px_, std::max(1.0, 0.035 * scale_px_per_m_));
  joint_radius_px_ = 1.5 * bone_radius_px_;

  foot_joints_ = footJoints(plan_);
  planted_ = plantedFeet(clip_, plan_, o.fps);

  // Grid and trail do not change from frame to frame: draw them once.
  static_layer_.assign(static_cast<size_t>(o.width) * o.supersample * o.height * o.supersample,
                       kBackground);
  const Canvas canvas{o.supersample, o.width * o.supersample, o.height * o.supersample,
                      &static_layer_};
  if (o.ground_grid) {
    const double extent = std::max(x_hi - x_lo, z_hi - z_lo);
    double spacing = 10;
    for (double s : {0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0})
      if (extent / s <= 6) {
        spacing = s;
        break;
      }
    // Cover the whole visible floor: the ground points under the image's corners.
    double gx_lo = x_lo, gx_hi = x_hi, gz_lo = z_lo, gz_hi = z_hi;
    for (double px : {0.0, double(o.width)})
      for (double py : {0.0, double(o.height)}) {
        const Vec3 g = groundPointOf(px, py);
        gx_lo = std::min(gx_lo, g.x);
        gx_hi = std::max(gx_hi, g.x);
        gz_lo = std::min(gz_lo, g.z);
        gz_hi = std::max(gz_hi, g.z);
      }
    while (std::max(gx_hi - gx_lo, gz_hi - gz_lo) / spacing > 100) spacing *= 2;
    const int i0 = static_cast<int>(std::floor(gx_lo / spacing));
    const int i1 = static_cast<int>(std::ceil(gx_hi / spacing));
    const int k0 = static_cast<int>(std::floor(gz_lo / spacing));
    const int k1 = static_cast<int>(std::ceil(gz_hi / spacing));
    auto line = [&](const Vec3& a, const Vec3& b) {
      const ScreenPoint p = project(a), q = project(b);
      canvas.capsule(p.x, p.y, q.x, q.y, 0.5, kGrid);
    };
    for (int i = i0; i <= i1; ++i)
      line({i * spacing, 0, k0 * spacing}, {i * spacing, 0, k1 * spacing});
    for (int k = k0; k <= k1; ++k)
      line({i0 * spacing, 0, k * spacing}, {i1 * spacing, 0, k * spacing});
  }
  if (o.root_trail) {
    for (int t = 0; t < clip_.frames; ++t) {
      const Vec3 a = clip_.joint(std::max(0, t - 1), kPelvis), b = clip_.joint(t, kPelvis);
      const ScreenPoint p = project({a.x, 0, a.z}), q = project({b.x, 0, b.z});
      canvas.capsule(p.x, p.y, q.x, q.y, 0.75, kTrail);
    }
  }
}

ScreenPoint StickFigureRenderer::project(const Vec3& p) const {
  return {offset_x_ + scale_px_per_m_ * dot(p, right_), offset_y_ - scale_px_per_m_ * dot(p, up_),
          dot(p, forward_)};
}

Vec3 StickFigureRenderer::groundPointOf(double px, double py) const {
  // Ground points map affinely onto the screen (orthographic camera): invert that 2x2 map.
  // The camera looks down at 25 deg, so the map is never singular.
  const double s = scale_px_per_m_;
  const double a = s * right_.x, b = s * right_.z, c = -s * up_.x, d = -s * up_.z;
  const double det = a * d - b * c;
  const double u = px - offset_x_, v = py - offset_y_;
  return {(d * u - b * v) / det, 0, (-c * u + a * v) / det};
}

bool StickFigureRenderer::footPlanted(int t, int joint) const {
  for (size_t k = 0; k < foot_joints_.size(); ++k)
    if (foot_joints_[k] == joint) return planted_[k].at(static_cast<size_t>(t));
  return false;
}

void StickFigureRenderer::draw(std::vector<uint8_t>& samples, int t) const {
  const int ss = options_.supersample;
  const Canvas canvas{ss, options_.width * ss, options_.height * ss, &samples};

  if (options_.foot_contacts) {
    // A flat disc on the floor under the foot: test each sample's ground point against it.
    const double s = scale_px_per_m_;
    const double radius_m = 2.2 * bone_radius_px_ / s;
    for (size_t k = 0; k < foot_joints_.size(); ++k) {
      if (!planted_[k][t]) continue;
      const Vec3 f = clip_.joint(t, foot_joints_[k]);
      const ScreenPoint centre = project({f.x, 0, f.z});
      const double reach = radius_m * s + 1;  // the ellipse's semi-axes are at most radius * s
      int x0, x1, y0, y1;
      Canvas::range(centre.x - reach, centre.x + reach, ss, canvas.width, &x0, &x1);
      Canvas::range(centre.y - reach, centre.y + reach, ss, canvas.height, &y0, &y1);
      for (int j = y0; j <= y1; ++j)
        for (int i = x0; i <= x1; ++i) {
          const Vec3 g = groundPointOf((i + 0.5) / ss, (j + 0.5) / ss);
          const double gx = g.x - f.x, gz = g.z - f.z;
          if (gx * gx + gz * gz <= radius_m * radius_m)
            samples[static_cast<size_t>(j) * canvas.width + i] = kContact;
        }
    }
  }

  // Bones and joints back to front.
  struct Primitive {
    double depth;
    int order;
    ScreenPoint a, b;
    double radius;
    uint8_t material;
  };
  std::vector<Primitive> prims;
  prims.reserve(2 * kNumJoints);
  std::array<ScreenPoint, kNumJoints> screen;
  std::array<double, kNumJoints> joint_depth;  // drawn over every bone that meets the joint
  for (int j = 0; j < kNumJoints; ++j) {
    screen[j] = projectJoint(t, j);
    joint_depth[j] = screen[j].depth;
  }
  for (int j = 0; j < kNumJoints; ++j) {
    const int parent = parentOf(j);
    if (parent < 0 || (clip_.joint(t, j) - clip_.joint(t, parent)).norm() < kMinDrawnBoneM)
      continue;
    const double depth = (screen[j].depth + screen[parent].depth) / 2;
    joint_depth[j] = std::min(joint_depth[j], depth);
    joint_depth[parent] = std::min(joint_depth[parent], depth);
    prims.push_back({depth, 2 * j, screen[parent], screen[j], bone_radius_px_,
                     static_cast<uint8_t>(kBoneFirst + int(bodyPartOf(j)))});
  }
  for (int j = 0; j < kNumJoints; ++j) {
    // Joints of zero-length bones (a tailless species' tail on the pelvis) are not drawn.
    const int parent = parentOf(j);
    if (parent >= 0 && (clip_.joint(t, j) - clip_.joint(t, parent)).norm() < kMinDrawnBoneM)
      continue;
    prims.push_back({joint_depth[j] - 1e-6, 2 * j + 1, screen[j], screen[j], joint_radius_px_,
                     static_cast<uint8_t>(kJointFirst + int(bodyPartOf(j)))});
  }
  std::sort(prims.begin(), prims.end(), [](const Primitive& x, const Primitive& y) {
    return x.depth != y.depth ? x.depth > y.depth : x.order < y.order;
  });
  for (const Primitive& p : prims) canvas.capsule(p.a.x, p.a.y, p.b.x, p.b.y, p.radius, p.material);
}

IndexedImage StickFigureRenderer::resolve(const std::vector<uint8_t>& samples) const {
  const int ss = options_.supersample, n = ss * ss, sw = options_.width * ss;
  IndexedImage image(options_.width, options_.height, 0);
  for (int y = 0; y < options_.height; ++y)
    for (int x = 0; x < options_.width; ++x) {
      int count[kNumMaterials] = {};
      for (int j = 0; j < ss; ++j) {
        const uint8_t* row = &samples[static_cast<size_t>(y * ss + j) * sw + x * ss];
        for (int i = 0; i < ss; ++i) ++count[row[i]];
      }
      if (count[kBackground] == n) continue;
      // The most frequent material other than the background; the later one on ties.
      int best = 1;
      for (int m = 2; m < kNumMaterials; ++m)
        if (count[m] >= count[best]) best = m;
      // Coverage shades only against the background; next to another material use full colour.
      const bool only_background_else = count[best] + count[kBackground] == n;
      const int level =
          only_background_else ? (count[best] * kShades + n - 1) / n : kShades;  // ceil
      image.at(x, y) = paletteIndex(best, level);
    }
  return image;
}

IndexedImage StickFigureRenderer::renderFrame(int t) const {
  if (t < 0 || t >= clip_.frames)
    throw std::out_of_range("stick figure frame " + std::to_string(t) + " outside 0.." +
                            std::to_string(clip_.frames - 1));
  std::vector<uint8_t> samples = static_layer_;
  draw(samples, t);
  return resolve(samples);
}

GifAnimation renderStickFigureGif(const MotionClip& clip, BodyPlan plan,
                                  const StickFigureOptions& options) {
  const StickFigureRenderer renderer(clip, plan, options);
  GifAnimation gif;
  gif.palette = StickFigureRenderer::palette();
  gif.delays_cs = gifFrameDelays(clip.frames, options.fps);
  gif.frames.reserve(static_cast<size_t>(clip.frames));
  for (int t = 0; t < clip.frames; ++t) gif.frames.push_back(renderer.renderFrame(t));
  return gif;
}

}  // namespace xmogen
