// The BVH reader on hand-written files: formats it must accept and bad input it must refuse
// with a message naming the file, the line and the problem (no crash, no NaN).
#include "core/bvh.h"

#include <catch2/catch.hpp>

#include "core/bvh_import.h"
#include "core/quat.h"

using namespace xmogen;

namespace {

// A two-joint rig: root with 6 channels in `root_order`, one child with 3 rotation channels.
std::string smallBvh(const std::string& root_order = "Zrotation Xrotation Yrotation",
                     const std::string& motion = "1 2 3 0 0 0 0 0 0\n4 5 6 90 0 0 0 0 90\n") {
  return "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition " +
         root_order +
         "\n  JOINT Leg\n  {\n    OFFSET 0 -1 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
         "    End Site\n    {\n      OFFSET 0 -1 0\n    }\n  }\n}\nMOTION\nFrames: 2\n"
         "Frame Time: 0.5\n" +
         motion;
}

std::string errorOf(const std::string& text) {
  try {
    parseBvh(text, "rig.bvh");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("bvh: hierarchy, channels, End Sites and FK", "[bvh]") {
  const BvhFile b = parseBvh(smallBvh(), "rig.bvh");
  REQUIRE(b.joints.size() == 3);
  CHECK(b.joints[2].end_site);
  CHECK(b.joints[2].name == "Leg_End");
  CHECK(b.channels_per_frame == 9);
  CHECK(b.frames == 2);
  CHECK(b.fps() == Approx(2));
  const auto p0 = bvhGlobalPositions(b, 0);
  CHECK(p0[0].x == 1);
  CHECK(p0[2].y == Approx(2 - 2));
  // Frame 1: root turned 90 deg about Z (Z first in ZXY order), the leg 90 deg about Y.
  const auto p1 = bvhGlobalPositions(b, 1);
  CHECK(p1[1].x == Approx(4 + 1).margin(1e-12));  // (0,-1,0) rotated 90 deg about Z is (1,0,0)
  CHECK(p1[1].y == Approx(5).margin(1e-12));
  CHECK(p1[2].x == Approx(4 + 2).margin(1e-12));
}

TEST_CASE("bvh: CRLF, tabs, mixed rotation orders and names with spaces", "[bvh]") {
  std::string text = smallBvh("Yrotation Xrotation Zrotation");
  std::string crlf;
  for (char c : text) {
    if (c == '\n')
      crlf += "\r\n";
    else if (c == ' ')
      crlf += '\t';
    else
      crlf += c;
  }
  const BvhFile a = parseBvh(crlf, "crlf.bvh");
  CHECK(a.joints.size() == 3);
  std::string spaced = smallBvh();
  spaced.replace(spaced.find("JOINT Leg"), 9, "JOINT Left Leg");
  CHECK(parseBvh(spaced, "s.bvh").joints[1].name == "Left Leg");
}

TEST_CASE("bvh: bad files are refused with file, line and problem", "[bvh]") {
  CHECK_THAT(errorOf(""), Catch::Contains("rig.bvh") && Catch::Contains("end of file"));
  CHECK_THAT(errorOf("HIERARCHY\nMOTION\n"), Catch::Contains("expected 'ROOT'"));
  const std::string good = smallBvh();
  // Truncated motion.
  CHECK_THAT(errorOf(good.substr(0, good.size() - 10)),
             Catch::Contains("expected 18 motion values") && Catch::Contains("found 14"));
  // Wrong channel count.
  std::string s = good;
  s.replace(s.find("CHANNELS 3"), 10, "CHANNELS 4");
  CHECK_THAT(errorOf(s), Catch::Contains("is not one of"));
  s = good;
  s.replace(s.find("CHANNELS 3"), 10, "CHANNELS 9");
  CHECK_THAT(errorOf(s), Catch::Contains("CHANNELS count 9"));
  // NaN / inf values.
  CHECK_THAT(errorOf(smallBvh("Zrotation Xrotation Yrotation",
                              "1 2 3 0 0 0 0 0 nan\n4 5 6 0 0 0 0 0 0\n")),
             Catch::Contains("not finite"));
  CHECK_THAT(errorOf(smallBvh("Zrotation Xrotation Yrotation",
                              "1 2 3 0 0 0 0 0 inf\n4 5 6 0 0 0 0 0 0\n")),
             Catch::Contains("not finite"));
  CHECK_THAT(
      errorOf(smallBvh("Zrotation Xrotation Yrotation", "1 2 x 0 0 0 0 0 0\n4 5 6 0 0 0 0 0 0\n")),
      Catch::Contains("expected a number, found 'x'"));
  // Absurd frame counts and frame times.
  s = good;
  s.replace(s.find("Frames: 2"), 9, "Frames: 99999999999");
  CHECK_THAT(errorOf(s), Catch::Contains("Frames is 99999999999"));
  s = good;
  s.replace(s.find("Frames: 2"), 9, "Frames: -3");
  CHECK_THAT(errorOf(s), Catch::Contains("Frames is -3"));
  s = good;
  s.replace(s.find("Frame Time: 0.5"), 15, "Frame Time: 0");
  CHECK_THAT(errorOf(s), Catch::Contains("Frame Time is 0"));
  s = good;  // milliseconds by mistake: would resample 2 frames into 2,000
  s.replace(s.find("Frame Time: 0.5"), 15, "Frame Time: 33.3");
  CHECK_THAT(errorOf(s), Catch::Contains("Frame Time is 33.3") && Catch::Contains("(0, 1]"));
  // Duplicate names (a "cycle" in a name-based hierarchy).
  s = good;
  s.replace(s.find("JOINT Leg"), 9, "JOINT Hips");
  CHECK_THAT(errorOf(s), Catch::Contains("'Hips' appears twice"));
  // Empty hierarchy and a second root.
  CHECK_THAT(errorOf("HIERARCHY\nROOT Hips\n{\n}\nMOTION\n"), Catch::Contains("expected 'OFFSET'"));
  CHECK_THAT(errorOf(good.substr(0, good.find("MOTION")) + "ROOT B\n{\nOFFSET 0 0 0\n}\n" +
                     good.substr(good.find("MOTION"))),
             Catch::Contains("a second ROOT"));
  // Unclosed braces.
  CHECK_THAT(errorOf(good.substr(0, good.find("MOTION") - 2)), Catch::Contains("end of file"));
  // Deep nesting does not overflow the stack.
  std::string deep = "HIERARCHY\nROOT J0\n{\nOFFSET 0 0 0\n";
  for (int i = 1; i < 400; ++i) deep += "JOINT J" + std::to_string(i) + "\n{\nOFFSET 0 0 0\n";
  CHECK_THAT(errorOf(deep), Catch::Contains("nested deeper than 256"));
}

TEST_CASE("bvh: values beyond float32 range are refused naming the line and the field", "[bvh]") {
  // Finite as doubles, but clips store float32: 1e300 became inf (a position) or NaN (an OFFSET,
  // through the unit detection) in the imported clip, with exit 0.
  std::string s = smallBvh();
  s.replace(s.find("OFFSET 0 -1 0"), 13, "OFFSET 0 1e300 0");
  CHECK_THAT(errorOf(s), Catch::StartsWith("rig.bvh:8: ") &&
                             Catch::Contains("OFFSET value '1e300' of 'Leg'") &&
                             Catch::Contains("float32"));
  s = smallBvh("Zrotation Xrotation Yrotation", "1 2 3 0 0 0 0 0 0\n-1e300 5 6 0 0 0 0 0 0\n");
  CHECK_THAT(errorOf(s), Catch::StartsWith("rig.bvh:20: ") &&
                             Catch::Contains("'-1e300' (frame 1, Hips Xposition)") &&
                             Catch::Contains("float32"));
  s = smallBvh("Zrotation Xrotation Yrotation", "1 2 3 0 0 0 0 0 0\n4 5 6 0 0 0 0 0 3.5e38\n");
  CHECK_THAT(errorOf(s), Catch::Contains("(frame 1, Leg Yrotation)"));
  // The largest float32 values still read.
  s = smallBvh("Zrotation Xrotation Yrotation", "1 2 3 0 0 0 0 0 0\n3.4e38 5 6 0 0 0 0 0 0\n");
  CHECK(parseBvh(s, "rig.bvh").values[9] == 3.4e38);
}

TEST_CASE("bvh: every truncation of a valid file is refused cleanly", "[bvh]") {
  const std::string good = smallBvh();
  for (size_t n = 0; n + 1 < good.size(); n += 3) {
    const std::string cut = good.substr(0, n);
    // Cutting inside the last number can leave a valid file with a shorter final value.
    try {
      parseBvh(cut, "cut.bvh");
    } catch (const std::runtime_error& e) {
      CHECK_THAT(e.what(), Catch::StartsWith("cut.bvh:"));
    }
  }
}

TEST_CASE("bvh import: a rig that cannot be mapped says what is missing", "[bvh]") {
  const BvhFile b = parseBvh(smallBvh(), "rig.bvh");
  try {
    importBvh(b, "rig.bvh", {}, nullptr);
    FAIL("expected a refusal");
  } catch (const std::runtime_error& e) {
    CHECK_THAT(e.what(), Catch::Contains("rig.bvh") && Catch::Contains("no legs found") &&
                             Catch::Contains("left_knee"));
  }
}

TEST_CASE("quaternions: Euler round trip for all six orders, with unwrapping", "[bvh]") {
  const int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& o : orders) {
    for (double a : {-170.0, -30.0, 0.0, 45.0, 179.0}) {
      for (double b : {-89.0, -10.0, 0.0, 60.0, 89.5}) {
        const double in[3] = {degToRad(a), degToRad(b), degToRad(0.5 * a + 20)};
        const Quat q = quatFromEuler(o, in);
        double out[3];
        eulerFromQuat(q, o, out);
        const Quat back = quatFromEuler(o, out);
        CHECK(std::abs(back.dot(q)) == Approx(1).margin(1e-9));
      }
    }
    // Unwrapping: a steady spin about the first axis gives a steadily growing angle.
    double prev[3] = {0, 0, 0};
    for (int k = 1; k <= 40; ++k) {
      const double in[3] = {degToRad(20.0 * k), 0.2, -0.1};
      double out[3];
      eulerFromQuat(quatFromEuler(o, in), o, out, prev);
      CHECK(out[0] == Approx(in[0]).margin(1e-6));
      for (int n = 0; n < 3; ++n) prev[n] = out[n];
    }
  }
}
