// xmogen convert IN OUT: any importable motion file (.bvh, .npy) to any exportable one (.glb,
// .bvh, .npy, .gif), through our 25-joint clips (core/bvh_import.h, core/clip_export.h).
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/fps_option.h"
#include "app/cli/preview_renderer.h"
#include "core/bvh.h"
#include "core/bvh_export.h"
#include "core/bvh_import.h"
#include "core/clip_export.h"
#include "core/clip_io.h"
#include "core/species_table.h"

namespace xmogen::cli {

namespace {

const char kUsage[] =
    "usage: xmogen convert IN OUT [--fps N] [--species NAME] [--name TAKE]\n"
    "                      [--mapping FILE.json] [--rotation-order ZYX] [--units m|cm]\n"
    "                      [--no-mesh]\n"
    "\n"
    "Converts motion between file types. IN: .bvh (any rig with a known joint-name table,\n"
    "including files written by xmogen) or .npy joint positions (T, 25|22, 3) at 20 fps.\n"
    "OUT: .glb (glTF 2.0 binary), .bvh, .npy (25 joints, metres, our conventions) or .gif\n"
    "(a preview).\n"
    "\n"
    "  --species NAME        species id; gives the body plan (required for .npy input unless\n"
    "                        OUT is .npy) and the leg length for BVH unit detection\n"
    "  --fps N               output frame rate in (0, 1000] (default 30 for .glb/.bvh, 20 for\n"
    "                        .npy/.gif; a .gif plays at most 50)\n"
    "  --name TAKE           glTF animation name (default: OUT's stem)\n"
    "  --mapping FILE.json   .bvh input: joint-name mapping for a rig the built-in tables miss\n"
    "                        ({\"joints\": {\"pelvis\": \"Hips\", ...}}; core/bvh_mapping.h)\n"
    "  --rotation-order XYZ  BVH channel order (default ZYX)\n"
    "  --units m|cm          BVH output length unit (default m)\n"
    "  --no-mesh             .glb: the armature only, without the bone mesh\n";

std::string lowerExtension(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// Files written by our BVH exporter use our joint names; no built-in rig table knows them. Their
// body plan shows in the rest pose: biped spines rise (+Y), quadruped spines run forward (+Z).
bool usesOurJointNames(const BvhFile& bvh, BodyPlan* plan) {
  const int pelvis = bvh.find(jointName(kPelvis)), spine3 = bvh.find(jointName(kSpine3));
  if (pelvis < 0 || spine3 < 0 || bvh.find(jointName(kLeftHip)) < 0) return false;
  const auto rest = bvhRestPositions(bvh);
  const Vec3 spine = rest[spine3] - rest[pelvis];
  *plan = std::abs(spine.y) >= std::abs(spine.z) ? BodyPlan::kBiped : BodyPlan::kQuadruped;
  return true;
}

int runConvert(const std::vector<std::string>& argv) {
  const Args args(argv, {"species", "fps", "name", "mapping", "rotation-order", "units"},
                  {"no-mesh"});
  if (args.positionals().size() != 2) throw UsageError("expected IN and OUT files");
  const std::filesystem::path in = args.positionals()[0], out = args.positionals()[1];
  if (!isExportableExtension(out))
    throw UsageError(std::string("OUT must end in ") + exportableExtensionsText() + ", got '" +
                     out.string() + "'");
  ClipExportOptions o;
  o.fps = exportFpsOption(args, {out}, 0);
  o.take_name = args.get("name", "");
  o.gltf_bone_mesh = !args.has("no-mesh");
  o.gif_preview = gifPreview();
  o.rotation_order = args.get("rotation-order", "ZYX");
  if (!isBvhRotationOrder(o.rotation_order))
    throw UsageError("--rotation-order expects a permutation of XYZ (e.g. ZYX, ZXY), got '" +
                     o.rotation_order + "'");
  if (args.has("units") && !parseBvhLengthUnit(args.get("units"), &o.bvh_unit))
    throw UsageError("--units expects m or cm, got '" + args.get("units") + "'");
  const Species* species =
      args.has("species") ? &builtinSpecies().at(args.get("species")) : nullptr;

  MotionClip clip;
  BodyPlan plan = species ? species->plan : BodyPlan::kBiped;
  const std::string in_ext = lowerExtension(in);
  if (args.has("mapping") && in_ext != ".bvh")
    throw UsageError("--mapping applies to .bvh input only, got '" + in.string() + "'");
  if (in_ext == ".bvh") {
    // The mapping is read first: a bad one is named before the BVH's own errors.
    std::optional<RigMapping> given;
    if (args.has("mapping")) given = loadRigMapping(args.get("mapping"));
    const BvhFile bvh = readBvh(in);
    BvhImportOptions io;
    if (species) io.expected_leg_m = species->hip_height_m;
    RigMapping own;
    BodyPlan file_plan;
    if (given) {
      io.mapping = &*given;  // the user's word wins over any table, ours included
    } else if (usesOurJointNames(bvh, &file_plan)) {
      own = xmogenRigMapping(file_plan);
      io.mapping = &own;
    }
    BvhImportReport report;
    clip = importBvh(bvh, in.string(), io, &report);
    if (species && report.plan != species->plan)
      throw std::runtime_error(in.string() + ": the rig is a " +
                               std::string(bodyPlanName(report.plan)) + " but species '" +
                               species->id + "' is a " + std::string(bodyPlanName(species->plan)));
    plan = report.plan;
  } else if (in_ext == ".npy") {
    clip = readClipNpy(in);
    if (!species && lowerExtension(out) != ".npy")
      throw UsageError(
          "--species is required to export .npy joint positions (it gives the "
          "body plan)");
  } else {
    throw std::runtime_error(in.string() +
                             ": cannot import this file type (expected .bvh or .npy)");
  }
  exportClip(out, plan, clip, kFps, o);
  std::printf("%s -> %s: %d frames at %d fps in, %s\n", in.string().c_str(), out.string().c_str(),
              clip.frames, kFps, std::string(bodyPlanName(plan)).c_str());
  return 0;
}

}  // namespace

const Command kConvertCommand{
    "convert", "", "any motion file (.bvh, .npy) -> .glb, .bvh, .npy or .gif", kUsage, runConvert};

}  // namespace xmogen::cli
