// One entry for "write this clip as that file": picks the exporter from the file extension
// (.glb -> gltf_export.h, .bvh -> bvh_export.h, .npy -> clip_io.h, .gif -> a preview: the
// caller's renderer or the stick figure of stick_figure_render.h). Used by `xmogen export`,
// `xmogen convert` and the studio's Export panel, so that all of them write the same files.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "core/bvh_export.h"
#include "core/gif_writer.h"
#include "core/motion_clip.h"

namespace xmogen {

struct ClipExportOptions {
  // Export frame rate (.glb, .bvh, and .npy/.gif when it differs from the clip's). 0 = 30 for
  // .glb and .bvh, the clip's own rate for .npy (datasets are 20 fps) and .gif (at most 50).
  double fps = 0;
  std::string take_name;       // glTF animation name; empty = the output file's stem
  bool gltf_bone_mesh = true;  // .glb: the skinned bone mesh beside the armature (gltf_export.h)
  std::string rotation_order = "ZYX";
  BvhLengthUnit bvh_unit = BvhLengthUnit::kMetres;
  // Draws a .gif preview of a clip at `fps` (the GL renderer, render/clip_preview.h, which
  // core cannot link: the CLI passes it in). Empty: the software stick figure.
  std::function<GifAnimation(const MotionClip& clip, BodyPlan plan, double fps)> gif_preview;
};

// Throws std::runtime_error naming the path when the extension is not one of those (or
// when writing fails); std::invalid_argument for an empty clip or a bad option.
void exportClip(const std::filesystem::path& path, BodyPlan plan, const MotionClip& clip,
                double clip_fps, const ClipExportOptions& options = {});

// The frame rate exportClip writes `path` at for an options.fps: fps itself, or for 0 the
// format's default (30 for .glb and .bvh, `clip_fps` for .npy and .gif). std::invalid_argument
// naming the file when the format cannot play that rate (a GIF above 50 fps), so that a verb can
// refuse it before generating instead of after.
double exportFps(const std::filesystem::path& path, double fps, double clip_fps);

// True for the extensions exportClip writes.
bool isExportableExtension(const std::filesystem::path& path);
// Those extensions for a message: ".npy, .glb, .bvh or .gif".
const char* exportableExtensionsText();

}  // namespace xmogen
