#include "core/clip_export.h"

#include <cctype>
#include <cstdio>
#include <stdexcept>

#include "core/clip_io.h"
#include "core/gif_writer.h"
#include "core/gltf_export.h"
#include "core/resample.h"
#include "core/stick_figure_render.h"
#include "core/utf8_text.h"

namespace xmogen {

namespace {
std::string lowerExtension(const std::filesystem::path& path) {
  std::string e = path.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}
}  // namespace

bool isExportableExtension(const std::filesystem::path& path) {
  const std::string e = lowerExtension(path);
  return e == ".glb" || e == ".bvh" || e == ".npy" || e == ".gif";
}

const char* exportableExtensionsText() { return ".npy, .glb, .bvh or .gif"; }

double exportFps(const std::filesystem::path& path, double fps, double clip_fps) {
  if (!(fps >= 0)) throw std::invalid_argument("export: fps must be > 0");
  const std::string e = lowerExtension(path);
  // .npy and .gif keep the clip's rate by default: the dataset's, and 20 fps is the one rate a
  // GIF's whole-centisecond delays give exactly.
  const double rate = fps > 0 ? fps : (e == ".npy" || e == ".gif" ? clip_fps : 30.0);
  if (e == ".gif" && rate > 50) {
    char got[32];
    std::snprintf(got, sizeof got, "%g", rate);
    throw std::invalid_argument(
        path.string() + ": a GIF plays at most 50 fps (whole-centisecond delays), got " + got);
  }
  return rate;
}

void exportClip(const std::filesystem::path& path, BodyPlan plan, const MotionClip& clip,
                double clip_fps, const ClipExportOptions& options) {
  const std::string e = lowerExtension(path);
  const double fps = exportFps(path, options.fps, clip_fps);
  if (e == ".glb") {
    GltfExportOptions o;
    o.fps = fps;
    o.bone_mesh = options.gltf_bone_mesh;
    std::string name = options.take_name.empty() ? path.stem().string() : options.take_name;
    // glTF's JSON is UTF-8; a file name need not be (Linux names are bytes). Keep the valid
    // part rather than fail after the motion was made.
    if (invalidUtf8Offset(name) != std::string::npos) name = utf8Prefix(name, name.size());
    if (name.empty()) name = "take";
    exportGltf(path, plan, {{name, clip, clip_fps}}, o);
  } else if (e == ".bvh") {
    BvhExportOptions o;
    o.fps = fps;
    o.rotation_order = options.rotation_order;
    o.unit = options.bvh_unit;
    exportBvh(path, plan, clip, clip_fps, o);
  } else if (e == ".npy") {
    writeClipNpy(path, fps == clip_fps ? clip : resampleClip(clip, clip_fps, fps));
  } else if (e == ".gif") {
    const MotionClip at_fps = fps == clip_fps ? clip : resampleClip(clip, clip_fps, fps);
    if (options.gif_preview) {
      writeGif(path, options.gif_preview(at_fps, plan, fps));
    } else {
      StickFigureOptions o;
      o.fps = fps;
      writeGif(path, renderStickFigureGif(at_fps, plan, o));
    }
  } else {
    throw std::runtime_error(path.string() + ": cannot export to this file type (expected " +
                             exportableExtensionsText() + ")");
  }
}

}  // namespace xmogen
