// core/stick_figure_render.h: a known pose lands where projectJoint says, in its body part's
// colours, with background elsewhere; the camera frames the whole clip; output is deterministic.
#include "core/stick_figure_render.h"

#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>

#include "core/png_writer.h"
#include "core/species_table.h"
#include "export_test_clips.h"
#include "gif_decode.h"

using namespace xmogen;

namespace {

MotionClip stillClip(const Species& s, int frames) {
  MotionClip clip(frames);
  const auto pose = restPose(s.plan, s.bones);
  for (int t = 0; t < frames; ++t) clip.setFrame(t, pose);
  return clip;
}

StickFigureOptions bareOptions() {  // the figure alone
  StickFigureOptions o;
  o.ground_grid = o.root_trail = o.foot_contacts = false;
  return o;
}

double distanceToSegment(double px, double py, const ScreenPoint& a, const ScreenPoint& b) {
  const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  const double u = len2 > 0 ? std::clamp(((px - a.x) * dx + (py - a.y) * dy) / len2, 0.0, 1.0) : 0;
  return std::hypot(px - a.x - u * dx, py - a.y - u * dy);
}

// Distance (pixels) from pixel centre (x, y) to the nearest projected bone or joint of frame t.
double distanceToFigure(const StickFigureRenderer& r, int t, int x, int y) {
  double best = 1e300;
  for (int j = 0; j < kNumJoints; ++j) {
    const ScreenPoint pj = r.projectJoint(t, j);
    const ScreenPoint pp = parentOf(j) >= 0 ? r.projectJoint(t, parentOf(j)) : pj;
    best = std::min(best, distanceToSegment(x + 0.5, y + 0.5, pj, pp));
  }
  return best;
}

}  // namespace

TEST_CASE("stick figure draws each body part at its projected joints", "[render]") {
  const Species& man = builtinSpecies().at("human_adult_man");
  const Species& tiger = builtinSpecies().at("tiger");
  struct Probe {
    const Species* species;
    std::vector<int> joints;
  };
  for (const Probe& probe : {Probe{&man, {kHead, kLeftWrist, kRightWrist, kLeftFoot, kRightFoot}},
                             Probe{&tiger, {kHead, kLeftWrist, kRightFoot, kTail3}}}) {
    INFO(probe.species->id);
    for (const StickFigureOptions& o : {StickFigureOptions{}, bareOptions()}) {
      const StickFigureRenderer r(stillClip(*probe.species, 2), probe.species->plan, o);
      const IndexedImage img = r.renderFrame(1);
      REQUIRE(img.width == 480);
      REQUIRE(img.height == 360);
      for (int j : probe.joints) {
        INFO(jointName(j));
        const ScreenPoint p = r.projectJoint(1, j);
        REQUIRE(p.x >= 0);
        REQUIRE(p.y >= 0);
        const auto part = StickFigureRenderer::figurePartOf(img.at(int(p.x), int(p.y)));
        REQUIRE(part.has_value());
        CHECK(*part == bodyPartOf(j));
        CHECK(img.at(int(p.x), int(p.y)) == StickFigureRenderer::jointIndex(bodyPartOf(j)));
      }
    }
  }
}

TEST_CASE("stick figure 3/4 view puts the subject's left on the right and up on top", "[render]") {
  const Species& man = builtinSpecies().at("human_adult_man");
  const StickFigureRenderer r(stillClip(man, 1), man.plan);
  CHECK(r.projectJoint(0, kLeftWrist).x > r.projectJoint(0, kRightWrist).x + 50);
  CHECK(r.projectJoint(0, kHead).y < r.projectJoint(0, kLeftFoot).y - 100);
  // Seen from the front-left: the left wrist is nearer than the right one.
  CHECK(r.projectJoint(0, kLeftWrist).depth < r.projectJoint(0, kRightWrist).depth);
  // From above: the floor in front of the subject (+Z) is lower on screen than behind it.
  CHECK(r.project({0, 0, 1}).y > r.project({0, 0, -1}).y);
}

TEST_CASE("stick figure leaves the background far from the skeleton", "[render]") {
  const Species& man = builtinSpecies().at("human_adult_man");
  const MotionClip clip = test::zooLikeClip(man, 30);
  const StickFigureRenderer bare(clip, man.plan, bareOptions());
  const StickFigureRenderer full(clip, man.plan);
  for (int t : {0, 17}) {
    const IndexedImage a = bare.renderFrame(t), b = full.renderFrame(t);
    int far = 0, near_figure = 0, background_far = 0, figure_far = 0;
    for (int y = 0; y < a.height; ++y)
      for (int x = 0; x < a.width; ++x) {
        const double d = distanceToFigure(bare, t, x, y);
        if (d > 12) {
          ++far;
          background_far += a.at(x, y) == StickFigureRenderer::backgroundIndex();
          figure_far += StickFigureRenderer::figurePartOf(b.at(x, y)).has_value();
        } else if (d < 1) {
          ++near_figure;
          CHECK(StickFigureRenderer::figurePartOf(a.at(x, y)).has_value());
        }
      }
    CHECK(far > a.width * a.height / 2);
    CHECK(near_figure > 100);
    CHECK(background_far == far);  // nothing but the figure is drawn without grid and trail
    CHECK(figure_far == 0);        // the floor layers never use figure colours
  }
}

TEST_CASE("stick figure camera frames the whole clip and stays fixed", "[render]") {
  for (const Species* s : test::zooTestSpecies()) {
    INFO(s->id);
    const MotionClip clip = test::zooLikeClip(*s, 80, 20, true);  // walks and turns round
    const StickFigureRenderer r(clip, s->plan);
    for (int t = 0; t < clip.frames; ++t)
      for (int j = 0; j < kNumJoints; ++j) {
        const ScreenPoint p = r.projectJoint(t, j);
        CHECK((p.x > 10 && p.x < 470 && p.y > 10 && p.y < 350));
      }
    // Fixed camera: a world point lands at the same pixel whatever the frame drawn.
    const ScreenPoint o1 = r.project({0, 0, 0});
    r.renderFrame(40);
    CHECK(r.project({0, 0, 0}).x == o1.x);
  }
}

TEST_CASE("stick figure draws grid, trail and planted-foot markers on the floor", "[render]") {
  const Species& man = builtinSpecies().at("human_adult_man");
  const MotionClip still = stillClip(man, 5);
  const StickFigureRenderer r(still, man.plan);
  for (int f : footJoints(man.plan)) CHECK(r.footPlanted(2, f));
  // A foot that slides at 1 m/s is not planted.
  MotionClip sliding = still;
  for (int t = 0; t < sliding.frames; ++t)
    sliding.setJoint(t, kLeftFoot, still.joint(t, kLeftFoot) + Vec3{0, 0, 0.05 * t});
  CHECK(!StickFigureRenderer(sliding, man.plan).footPlanted(2, kLeftFoot));

  // Non-figure, non-background pixels come from the floor layers only.
  auto floorPixels = [](const IndexedImage& img) {
    int n = 0;
    for (uint8_t p : img.pixels)
      n += p != StickFigureRenderer::backgroundIndex() &&
           !StickFigureRenderer::figurePartOf(p).has_value();
    return n;
  };
  CHECK(floorPixels(StickFigureRenderer(still, man.plan, bareOptions()).renderFrame(0)) == 0);
  StickFigureOptions o = bareOptions();
  o.foot_contacts = true;
  const int contacts = floorPixels(StickFigureRenderer(still, man.plan, o).renderFrame(0));
  CHECK(contacts > 20);
  const int everything = floorPixels(r.renderFrame(0));
  CHECK(everything > contacts + 1000);  // grid lines across the image
}

TEST_CASE("stick figure rendering is deterministic", "[render]") {
  const Species& tiger = builtinSpecies().at("tiger");
  const MotionClip clip = test::zooLikeClip(tiger, 12);
  const std::string a = encodeGif(renderStickFigureGif(clip, tiger.plan));
  const std::string b = encodeGif(renderStickFigureGif(clip, tiger.plan));
  CHECK(a == b);
  const GifAnimation gif = renderStickFigureGif(clip, tiger.plan);
  CHECK(gif.frames.size() == 12);
  CHECK(gif.delays_cs == std::vector<int>(12, 5));
  CHECK(StickFigureRenderer::palette().size() <= 64);
  // Consecutive frames of a moving clip differ.
  CHECK(gif.frames[0].pixels != gif.frames[6].pixels);
}

TEST_CASE("stick figure refuses invalid clips and options", "[render]") {
  const Species& man = builtinSpecies().at("human_adult_man");
  const MotionClip clip = stillClip(man, 2);
  StickFigureOptions o;
  o.width = 8;
  CHECK_THROWS_WITH(StickFigureRenderer(clip, man.plan, o), Catch::Contains("size"));
  o = {};
  o.supersample = 5;
  CHECK_THROWS_WITH(StickFigureRenderer(clip, man.plan, o), Catch::Contains("supersample"));
  CHECK_THROWS_AS(StickFigureRenderer(MotionClip(), man.plan), std::invalid_argument);
  MotionClip nan = clip;
  nan.xyz[7] = std::nanf("");
  CHECK_THROWS_WITH(StickFigureRenderer(nan, man.plan), Catch::Contains("not finite"));
  CHECK_THROWS_AS(StickFigureRenderer(clip, man.plan).renderFrame(2), std::out_of_range);
}

TEST_CASE("png writer round-trips a rendered frame", "[render][png]") {
  const Species& man = builtinSpecies().at("human_adult_man");
  const StickFigureRenderer r(test::zooLikeClip(man, 3), man.plan);
  const IndexedImage img = r.renderFrame(2);
  const auto& pal = StickFigureRenderer::palette();
  const test::DecodedPng png = test::decodePng(encodePng(img, pal));
  REQUIRE(png.ok);
  REQUIRE(png.width == img.width);
  REQUIRE(png.height == img.height);
  int bad = 0;
  for (size_t i = 0; i < img.pixels.size(); ++i) {
    const Rgb c = pal[img.pixels[i]];
    bad += png.rgb[3 * i] != c.r || png.rgb[3 * i + 1] != c.g || png.rgb[3 * i + 2] != c.b;
  }
  CHECK(bad == 0);
  IndexedImage broken = img;
  broken.pixels[3] = 200;
  CHECK_THROWS_WITH(encodePng(broken, pal), Catch::Contains("pixels[3]"));
}
