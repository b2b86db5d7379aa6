// Software stick-figure preview of a clip (issue 6's GIF previews until the GL renderer of issue
// 7 replaces it): palette-indexed frames, no GL, deterministic (the same clip and options give
// the same bytes on every machine: plain double arithmetic, no threads, no time).
//
// Camera: orthographic, fixed for the whole clip, looking from the subject's front-left and
// above (azimuth 35 deg from +Z towards +X, the subject's left; elevation 25 deg), so that a
// subject facing +Z is seen in 3/4 view with its left side on the right of the image. It is
// fitted to the screen-space bounding box of every joint of every frame and of their ground
// points, so the whole clip, its trail and its contacts stay in view and nothing moves the
// camera. Orthographic rather than perspective: the framing is exact and a joint lands where a
// simple affine formula says (projectJoint), which is what the tests check.
//
// Drawn per frame, back to front: ground grid on y = 0 over the whole visible floor (spacing
// 0.1 .. 10 m chosen from the clip's extent), the root's ground trail over the whole clip,
// foot-contact markers (an ellipse on the floor under a foot that is planted: within 3 cm of its
// lowest height and slower than 0.3 m/s horizontally: stricter than core/foot_cleanup.h's detector,
// so a marked foot stands still), then bones as
// thick segments and joints as discs, depth-sorted (painter's algorithm), coloured per body part.
// Edges are anti-aliased by supersampling: each pixel's samples pick a material and its coverage
// selects one of four shades blended with the background, all from the fixed palette().
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "core/body_parts.h"
#include "core/gif_writer.h"
#include "core/indexed_image.h"
#include "core/motion_clip.h"
#include "core/skeleton.h"

namespace xmogen {

// Validity: 1. 16 <= width, height <= 4096; 2. 1 <= supersample <= 4; 3. 0 < fps <= 1000.
struct StickFigureOptions {
  int width = 480, height = 360;  // output pixels
  int supersample = 2;            // samples per pixel along each axis
  double fps = kFps;              // the clip's frame rate: foot speeds and GIF delays
  bool ground_grid = true;
  bool root_trail = true;
  bool foot_contacts = true;
};

// A world point on screen: pixels of the output image, x right and y down, pixel (i, j)
// covering [i, i+1) x [j, j+1); depth in metres along the viewing direction (larger = farther).
struct ScreenPoint {
  double x = 0, y = 0, depth = 0;
};

class StickFigureRenderer {
 public:
  // Throws std::invalid_argument for an empty clip, a non-finite position or invalid options.
  StickFigureRenderer(const MotionClip& clip, BodyPlan plan,
                      const StickFigureOptions& options = {});

  int frames() const { return clip_.frames; }
  const StickFigureOptions& options() const { return options_; }

  ScreenPoint project(const Vec3& world) const;
  // The point on the floor (y = 0) that pixel position (px, py) shows.
  Vec3 groundPointOf(double px, double py) const;
  ScreenPoint projectJoint(int frame, int joint) const {
    return project(clip_.joint(frame, joint));
  }

  // Frame t (0 <= t < frames(), else std::out_of_range) as indices into palette().
  IndexedImage renderFrame(int t) const;

  // The fixed palette (fewer than 64 colours) and what its indices mean.
  static const std::vector<Rgb>& palette();
  static uint8_t backgroundIndex() { return 0; }
  // Fully covered bone / joint colour of a body part.
  static uint8_t boneIndex(BodyPart part);
  static uint8_t jointIndex(BodyPart part);
  // The body part a palette index draws (bone or joint, any shade); nullopt for background,
  // grid, trail and contact markers.
  static std::optional<BodyPart> figurePartOf(uint8_t index);

  // Whether foot joint j is planted at frame t (the markers' rule; exposed for tests).
  bool footPlanted(int t, int joint) const;

 private:
  void drawStaticLayer();
  void draw(std::vector<uint8_t>& samples, int t) const;
  IndexedImage resolve(const std::vector<uint8_t>& samples) const;

  MotionClip clip_;
  BodyPlan plan_;
  StickFigureOptions options_;
  Vec3 right_, up_, forward_;  // camera basis (forward points into the screen)
  double scale_px_per_m_ = 1, offset_x_ = 0, offset_y_ = 0;
  double bone_radius_px_ = 2, joint_radius_px_ = 3;
  std::vector<uint8_t> static_layer_;  // grid and trail samples, shared by every frame
  std::vector<int> foot_joints_;
  std::vector<std::vector<uint8_t>> planted_;  // [foot index][frame]
};

// Every frame of the clip as one animated GIF played at options.fps (the clip's own frame rate:
// resample first with core/resample.h for another one); delays from gifFrameDelays(), so
// options.fps must be at most 50.
GifAnimation renderStickFigureGif(const MotionClip& clip, BodyPlan plan,
                                  const StickFigureOptions& options = {});

}  // namespace xmogen
