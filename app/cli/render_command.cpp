// xmogen render IN.npy --species NAME --gif OUT.gif | --png OUT.png | --out DIR: previews drawn
// by the GL renderer offscreen (render/clip_preview.h, EGL device or OSMesa: no display needed),
// or by the software stick figure (core/stick_figure_render.h) with --software or when this
// build or machine has no OpenGL.
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/preview_renderer.h"
#include "core/atomic_file.h"
#include "core/clip_io.h"
#include "core/color_quantize.h"
#include "core/gif_writer.h"
#include "core/png_writer.h"
#include "core/resample.h"
#include "core/species_table.h"
#include "core/stick_figure_render.h"

namespace xmogen::cli {

namespace {

namespace fs = std::filesystem;

const char kUsage[] =
    "usage: xmogen render IN.npy --species NAME (--gif OUT.gif | --png OUT.png | --out DIR)\n"
    "                     [--fps 20] [--size 480x360] [--frame N] [--software]\n"
    "\n"
    "Draws a clip of joint positions (IN: float32 (T, 25, 3) or HumanML3D (T, 22, 3), metres,\n"
    "20 fps): shaded bones and joints coloured by body part (trunk grey, left blue, right\n"
    "orange, tail purple), ground grid with soft contact shadows, root trail, planted-foot\n"
    "markers, seen in 3/4 view from the front-left by a fixed camera that frames the whole\n"
    "clip, or one that follows the root when the clip travels more than 1.5 x the figure's\n"
    "size. Rendered with OpenGL offscreen (EGL device, else OSMesa; XMOGEN_GL_BACKEND=egl or\n"
    "osmesa forces one), anti-aliased; the GIF's palette is fitted to its frames.\n"
    "\n"
    "  --species NAME  species id from the species table; gives the body plan (feet)\n"
    "  --gif OUT.gif   animated GIF of every frame, looping\n"
    "  --png OUT.png   one frame (--frame) as PNG\n"
    "  --out DIR       every frame as DIR/frame_0000.png, frame_0001.png, ... (DIR is created;\n"
    "                  frame_NNNN.png files left there by a longer earlier clip are removed)\n"
    "  --fps N         frame rate of the output, the clip resampled to it (default 20; GIF at\n"
    "                  most 50: GIF delays are whole centiseconds, 20 fps is 5 cs exactly)\n"
    "  --size WxH      image size in pixels, 16..4096 each (default 480x360)\n"
    "  --frame N       which frame --png draws, counted at --fps (default 0)\n"
    "  --software      the software stick figure instead (also used when no GL context comes\n"
    "                  up; a warning says why)\n";

void parseSize(const std::string& text, StickFigureOptions* o) {
  static const std::regex kSize("([0-9]{1,5})x([0-9]{1,5})");
  std::smatch m;
  if (!std::regex_match(text, m, kSize))
    throw UsageError("--size expects WxH such as 480x360, got '" + text + "'");
  o->width = std::stoi(m[1]);
  o->height = std::stoi(m[2]);
  if (o->width < 16 || o->width > 4096 || o->height < 16 || o->height > 4096)
    throw UsageError("--size must be 16..4096 in each direction, got '" + text + "'");
}

bool hasExtension(const fs::path& p, const char* ext) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e == ext;
}

// frame_0000.png style names of earlier runs beyond `frames` in `dir`.
std::vector<fs::path> staleFrames(const fs::path& dir, int frames) {
  static const std::regex kFrame("frame_([0-9]{4,})\\.png");
  std::vector<fs::path> stale;
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    // A number of 10 digits or more is past any clip, and past stol's range.
    if (entry.is_regular_file() && std::regex_match(name, m, kFrame) &&
        (m[1].length() > 9 || std::stol(m[1]) >= frames))
      stale.push_back(entry.path());
  }
  return stale;
}

int runRender(const std::vector<std::string>& argv) {
  const Args args(argv, {"species", "gif", "png", "out", "fps", "size", "frame"}, {"software"});
  if (args.positionals().size() != 1) throw UsageError("expected one input file IN.npy");
  const fs::path in = args.positionals()[0];
  const int outputs = args.has("gif") + args.has("png") + args.has("out");
  if (outputs != 1) throw UsageError("choose exactly one of --gif, --png and --out");
  if (args.has("gif") && !hasExtension(args.get("gif"), ".gif"))
    throw UsageError("--gif must end in .gif, got '" + args.get("gif") + "'");
  if (args.has("png") && !hasExtension(args.get("png"), ".png"))
    throw UsageError("--png must end in .png, got '" + args.get("png") + "'");
  if (args.has("frame") && !args.has("png")) throw UsageError("--frame goes with --png");
  StickFigureOptions o;
  o.fps = args.getDouble("fps", kFps);
  const double max_fps = args.has("gif") ? 50 : 240;
  if (!(o.fps > 0) || o.fps > max_fps)
    throw UsageError("--fps must be in (0, " + std::to_string(int(max_fps)) + "]" +
                     (args.has("gif") ? " for a GIF (whole-centisecond delays)" : ""));
  if (args.has("size")) parseSize(args.get("size"), &o);
  const long frame = args.getInt("frame", 0, 0, 1000000);
  const std::string species_id = args.get("species");  // required: a usage error when absent

  // Unknown species or unreadable clip: runtime errors naming them (exit 1), nothing written.
  const Species& species = builtinSpecies().at(species_id);
  MotionClip clip = readClipNpy(in);
  if (o.fps != kFps) clip = resampleClip(clip, kFps, o.fps);
  if (args.has("png") && frame >= clip.frames)
    throw std::runtime_error(in.string() + ": --frame " + std::to_string(frame) +
                             " is outside the clip's frames 0.." + std::to_string(clip.frames - 1) +
                             " at " + args.get("fps", "20") + " fps");
  if (args.has("out") && fs::exists(args.get("out")) && !fs::is_directory(args.get("out")))
    throw std::runtime_error(args.get("out") + ": exists and is not a directory");

  const auto start = std::chrono::steady_clock::now();
  const auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const std::string what = in.string() + ": " + std::to_string(clip.frames) + " frames of " +
                           species.id + " at " + args.get("fps", "20") + " fps, " +
                           std::to_string(o.width) + "x" + std::to_string(o.height);
  // GL when built and a context comes up (else nullptr: a warning said why), else software.
  std::unique_ptr<GlFrameSource> gl;
  if (!args.has("software")) gl = glFrameSource(clip, species.plan, o.fps, o.width, o.height);
  const char* drawn_by = gl ? "GL" : "stick figure";
  if (args.has("gif")) {
    const fs::path out = args.get("gif");
    GifAnimation gif;
    if (gl) {
      std::vector<RgbImage> frames;
      for (int t = 0; t < clip.frames; ++t) frames.push_back(gl->frame(t));
      gif = quantizeFrames(frames);
      gif.delays_cs = gifFrameDelays(clip.frames, o.fps);
    } else {
      gif = renderStickFigureGif(clip, species.plan, o);
    }
    const std::string bytes = encodeGif(gif);
    writeFileAtomically(out, bytes);
    std::printf("%s -> %s (%s, %.1f KiB, %.2f s)\n", what.c_str(), out.string().c_str(), drawn_by,
                bytes.size() / 1024.0, seconds());
    return 0;
  }
  std::unique_ptr<StickFigureRenderer> software;
  if (!gl) software = std::make_unique<StickFigureRenderer>(clip, species.plan, o);
  const auto writeFrame = [&](const fs::path& path, int t) {
    if (gl)
      writePng(path, gl->frame(t));
    else
      writePng(path, software->renderFrame(t), StickFigureRenderer::palette());
  };
  if (args.has("png")) {
    const fs::path out = args.get("png");
    writeFrame(out, static_cast<int>(frame));
    std::printf("%s -> %s (%s, frame %ld, %.2f s)\n", what.c_str(), out.string().c_str(), drawn_by,
                frame, seconds());
    return 0;
  }
  const fs::path dir = args.get("out");
  fs::create_directories(dir);
  for (int t = 0; t < clip.frames; ++t) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", t);
    writeFrame(dir / name, t);
  }
  for (const fs::path& p : staleFrames(dir, clip.frames)) fs::remove(p);
  std::printf("%s -> %s/frame_0000.png .. frame_%04d.png (%s, %.2f s)\n", what.c_str(),
              dir.string().c_str(), clip.frames - 1, drawn_by, seconds());
  return 0;
}

}  // namespace

const Command kRenderCommand{"render", "",
                             "preview of a joints .npy as GIF or PNG frames (GL offscreen)", kUsage,
                             runRender};

}  // namespace xmogen::cli
