// xmogen tpose --species NAME [--samples K] [--seed S] [--model BUNDLE] --out FILE: T-poses of
// individuals of a species from the CGAE part of a bundle (models/cgae.h). NAME may be any
// WordNet animal or person, trained on or not.

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/preview_renderer.h"
#include "core/species_table.h"

#if XMOGEN_HAVE_TORCH
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/clip_export.h"
#include "core/gltf_export.h"
#include "core/npy.h"
#include "models/bundle.h"
#include "models/bundle_parts.h"
#include "models/cgae.h"
#include "models/model_config.h"
#endif

namespace xmogen::cli {

namespace {

const char kUsage[] =
    "usage: xmogen tpose --species NAME [--samples K] [--seed S] [--model BUNDLE] --out FILE\n"
    "\n"
    "Samples K individuals of a species from the CGAE of a trained bundle: the typical member\n"
    "(z = 0) first, then K-1 draws of z ~ N(0, I). NAME is a species of the bundle's table (id,\n"
    "display name or WordNet lemma) or any WordNet animal or person, e.g. \"okapi\"; an unknown\n"
    "name exits with code 1 and suggestions.\n"
    "\n"
    "  --samples K   individuals (default 1)\n"
    "  --seed S      seed of the z draws (default 0); the same seed writes the same bytes\n"
    "  --model DIR   bundle with a \"cgae\" part (default resources/models/default)\n"
    "  --out FILE    .npy: float32 (K, 25, 3) joint positions in metres, floor at y = 0;\n"
    "                .json: name resolution, z, bone lengths and joints of every sample;\n"
    "                .glb: one one-frame take per sample; .bvh: one skeleton (K = 1 only)\n";

#if XMOGEN_HAVE_TORCH

std::string jsonOf(const std::string& name, const ResolvedSpecies& s,
                   const std::vector<TposeSample>& samples) {
  nlohmann::ordered_json j;
  j["species"] = name;
  j["table_entry"] = s.table_entry ? nlohmann::ordered_json(s.table_entry->id) : nullptr;
  j["plan"] = s.plan == BodyPlan::kBiped ? "biped" : "quadruped";
  j["plan_source"] = s.plan_source;
  j["units"] = "metres";
  j["samples"] = nlohmann::ordered_json::array();
  for (const TposeSample& t : samples) {
    nlohmann::ordered_json sample;
    sample["z"] = t.z;
    sample["bones"] = std::vector<double>(t.bones.begin(), t.bones.end());
    auto joints = nlohmann::ordered_json::array();
    for (const Vec3& p : t.joints) joints.push_back({p.x, p.y, p.z});
    sample["joints"] = joints;
    j["samples"].push_back(sample);
  }
  return j.dump(2) + "\n";
}

MotionClip oneFrame(const TposeSample& t) {
  MotionClip clip(1);
  for (int j = 0; j < kNumJoints; ++j) clip.setJoint(0, j, t.joints[j]);
  return clip;
}

int runTpose(const std::vector<std::string>& argv) {
  const Args args(argv, {"species", "samples", "seed", "model", "out"}, {});
  if (!args.positionals().empty())
    throw UsageError("unexpected argument '" + args.positionals().front() + "'");
  const std::string name = args.get("species");
  const std::filesystem::path out = args.get("out");
  const int samples = static_cast<int>(args.getInt("samples", 1, 1, 10000));
  const uint64_t seed = static_cast<uint64_t>(args.getInt("seed", 0, 0, 1L << 62));
  std::string ext = out.extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (ext != ".npy" && ext != ".json" && ext != ".glb" && ext != ".bvh")
    throw UsageError("--out must end in .npy, .json, .glb or .bvh, got '" + out.string() + "'");
  if (ext == ".bvh" && samples > 1)
    throw UsageError("a .bvh file holds one skeleton; use .glb, .npy or .json for --samples " +
                     std::to_string(samples));

  const std::filesystem::path model_dir = args.has("model")
                                              ? std::filesystem::path(args.get("model"))
                                              : resourceDir() / "models" / "default";
  if (!std::filesystem::is_directory(model_dir))
    throw std::runtime_error("model bundle " + model_dir.string() +
                             " does not exist (train one with `xmogen train` or pass --model)");
  const Bundle bundle = Bundle::open(model_dir);
  const ModelConfig config = bundleConfig(bundle);
  const SpeciesTable table = bundleSpecies(bundle);
  // Resolve before loading weights: a typo is reported at once, with suggestions.
  const ResolvedSpecies resolved = resolveSpecies(name, table);
  Cgae model = loadCgaePart(bundle, config.cgae);
  const std::vector<TposeSample> poses = sampleTposes(model, name, samples, seed, true, 1.0, table);

  if (ext == ".npy") {
    std::vector<float> xyz;
    for (const TposeSample& t : poses)
      for (const Vec3& p : t.joints)
        for (double v : {p.x, p.y, p.z}) xyz.push_back(static_cast<float>(v));
    writeNpyFloat32(out, {samples, kNumJoints, 3}, xyz.data());
  } else if (ext == ".json") {
    writeFileAtomically(out, jsonOf(name, resolved, poses));
  } else if (ext == ".glb") {
    std::vector<GltfTake> takes;
    for (size_t k = 0; k < poses.size(); ++k)
      takes.push_back(
          {k == 0 ? "typical" : "sample" + std::to_string(k), oneFrame(poses[k]), kFps});
    exportGltf(out, resolved.plan, takes);
  } else {
    ClipExportOptions o;
    o.gif_preview = gifPreview();
    exportClip(out, resolved.plan, oneFrame(poses.front()), kFps, o);
  }
  std::printf("wrote %d T-pose%s of %s (%s, plan from %s) to %s\n", samples,
              samples == 1 ? "" : "s", name.c_str(),
              resolved.table_entry ? "in the table" : "through WordNet",
              resolved.plan_source.c_str(), out.string().c_str());
  return 0;
}

#else

int runTpose(const std::vector<std::string>&) {
  throw std::runtime_error("this xmogen was built without LibTorch: the CGAE is unavailable");
}

#endif

}  // namespace

const Command kTposeCommand{"tpose", "", "T-poses of a species (any WordNet animal) from the CGAE",
                            kUsage, runTpose};

}  // namespace xmogen::cli
