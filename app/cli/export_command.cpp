// xmogen export IN.npy --species NAME --out OUT: joint positions -> glTF or BVH (or a resampled
// .npy, a .gif preview) through core/clip_export.h; rotations solved by core/rotation_solver.h.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/fps_option.h"
#include "app/cli/preview_renderer.h"
#include "core/bvh_export.h"
#include "core/clip_export.h"
#include "core/clip_io.h"
#include "core/species_table.h"

namespace xmogen::cli {

namespace {

const char kUsage[] =
    "usage: xmogen export IN.npy --species NAME --out OUT.glb|.bvh|.npy|.gif [--fps 30]\n"
    "                     [--name TAKE] [--rotation-order ZYX] [--units m|cm] [--no-mesh]\n"
    "\n"
    "Solves joint rotations for a clip of joint positions (IN: float32 (T, 25, 3) or HumanML3D\n"
    "(T, 22, 3), metres, 20 fps) and writes it as glTF 2.0 binary (.glb: a skeleton of 25 named\n"
    "joint nodes, an armature skin, a mesh of the bones skinned to it, one animation) or BVH\n"
    "(.bvh), resampled to --fps.\n"
    "\n"
    "  --species NAME        species id from the species table; gives the body plan\n"
    "  --out FILE            .glb or .bvh (.npy: a resampled copy; .gif: a preview, drawn with\n"
    "                        GL, or the stick figure where no GL context comes up)\n"
    "  --fps N               export frame rate in (0, 1000], e.g. 20, 24, 30, 60 (default 30\n"
    "                        for .glb/.bvh, 20 for .npy/.gif: every .npy reader takes 20 fps;\n"
    "                        a .gif plays at most 50)\n"
    "  --name TAKE           glTF animation name (default: the output file's stem)\n"
    "  --rotation-order XYZ  BVH channel order for every joint (default ZYX)\n"
    "  --units m|cm          BVH length unit (default m)\n"
    "  --no-mesh             .glb: the armature only, without the bone mesh\n";

int runExport(const std::vector<std::string>& argv) {
  const Args args(argv, {"species", "out", "fps", "name", "rotation-order", "units"}, {"no-mesh"});
  if (args.positionals().size() != 1) throw UsageError("expected one input file IN.npy");
  const std::filesystem::path in = args.positionals()[0];
  const std::filesystem::path out = args.get("out");
  if (!isExportableExtension(out))
    throw UsageError(std::string("--out must end in ") + exportableExtensionsText() + ", got '" +
                     out.string() + "'");
  ClipExportOptions o;
  // 0: each format's own default (core/clip_export.h exportFps), as generate and convert have.
  o.fps = exportFps(out, exportFpsOption(args, {out}, 0), kFps);
  o.take_name = args.get("name", "");
  o.gltf_bone_mesh = !args.has("no-mesh");
  o.gif_preview = gifPreview();
  o.rotation_order = args.get("rotation-order", "ZYX");
  if (!isBvhRotationOrder(o.rotation_order))
    throw UsageError("--rotation-order expects a permutation of XYZ (e.g. ZYX, ZXY), got '" +
                     o.rotation_order + "'");
  if (args.has("units") && !parseBvhLengthUnit(args.get("units"), &o.bvh_unit))
    throw UsageError("--units expects m or cm, got '" + args.get("units") + "'");
  // Unknown species: at() throws with near-miss suggestions -> exit 1.
  const Species& species = builtinSpecies().at(args.get("species"));
  const MotionClip clip = readClipNpy(in);
  exportClip(out, species.plan, clip, kFps, o);
  std::printf("%s: %d frames of %s (%s) -> %s at %g fps\n", in.string().c_str(), clip.frames,
              species.id.c_str(), std::string(bodyPlanName(species.plan)).c_str(),
              out.string().c_str(), o.fps);
  return 0;
}

}  // namespace

const Command kExportCommand{"export", "",
                             "joint positions (.npy) -> glTF (.glb) or BVH with solved rotations",
                             kUsage, runExport};

}  // namespace xmogen::cli
