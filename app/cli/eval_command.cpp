// xmogen eval: the paper's tables on a dataset's test split (models/evaluation.h), judged by a
// separately trained evaluator (models/evaluator.h).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/generation_args.h"
#include "models/compute_threads.h"
#include "models/config_variants.h"

#if XMOGEN_HAVE_TORCH
#include "core/atomic_file.h"
#include "core/dataset.h"
#include "core/eval_table.h"
#include "core/species_table.h"
#include "models/bundle.h"
#include "models/bundle_parts.h"
#include "models/evaluation.h"
#include "models/evaluator.h"
#include "models/sampler.h"
#endif

namespace xmogen::cli {

namespace {

std::string usage() {
  return std::string(
             "usage: xmogen eval --data DIR [--model BUNDLE] [--evaluator EVAL_BUNDLE]\n"
             "                   [--table generation|compressors|ablations] [--split "
             "test|test_unseen|val]\n"
             "                   [--repeats N] [--max-texts N] [--multimodality] [--by-species]\n"
             "                   [--variants DIR] [--skeleton cgae|reference]\n"
             "                   [--json OUT] [--seed S] [--batch B] [model and sampler options]\n"
             "\n"
             "Generates a motion for every caption of a test split and judges it with the "
             "evaluator's\n"
             "text-motion embeddings: R-precision top-1/2/3 (shuffled batches of 32), FID, "
             "MM-Dist,\n"
             "Diversity (300 pairs), MME (m), foot skating (mean contact speed, share of skating "
             "contact\n"
             "frames) and floor penetration; a Real row judges the ground truth the same way. "
             "Every\n"
             "figure is mean ± 1.96σ/√n over the repeats, each with its own caption choice, crops "
             "and\n"
             "generation seeds.\n"
             "\n"
             "  --data DIR          dataset folder (xmogen data synth / import) with the split\n"
             "  --evaluator DIR     evaluator bundle, `xmogen train evaluator` (default\n"
             "                      resources/models/evaluator)\n"
             "  --table NAME        generation (default): Real and the model;\n"
             "                      compressors: reconstructions through the model's AE and the "
             "VQ, FSQ,\n"
             "                      RVQ variants (Top-1, FID, MM-Dist, MME), as the paper's Table "
             "3,\n"
             "                      and the model's AE decoded as generation decodes (the "
             "species'\n"
             "                      skeleton, foot cleanup): the floor its decoder sets for "
             "generation;\n"
             "                      ablations: the model against its variants no_words, no_cgae,\n"
             "                      no_morph, no_mcm and the MARDM-like baseline, as Table 4\n"
             "  --variants DIR      where variant bundles are, one folder per variant name "
             "(default\n"
             "                      BUNDLE.variants); a missing one is listed with the command to "
             "train it\n"
             "  --split NAME        test (default), test_unseen (species held out of training) or "
             "val\n"
             "                      (the validation clips: choose generation options there, then\n"
             "                      report them on test)\n"
             "  --repeats N         repeats (default 10)\n"
             "  --max-texts N       evaluate a fixed subset of N test clips (default: all)\n"
             "  --multimodality     also MultiModality: 30 generations of each of 96 texts, 10 "
             "pairs\n"
             "  --by-species        also a row per species for Real and each model (\"X-MoGen / "
             "okapi\")\n"
             "                      with MME, skating and penetration over that species' clips "
             "only\n"
             "                      (generation and ablations tables)\n"
             "  --skeleton WHICH    cgae (default): generate on the CGAE's skeleton for each "
             "species, as\n"
             "                      `xmogen generate` does; reference: on the dataset's reference "
             "bones\n"
             "                      (a perfect prior: on held-out species, what the prior's error "
             "costs)\n"
             "  --json OUT          also write the table as JSON (atomically)\n"
             "  --seed S            seed of caption choice, crops and generations (default 0)\n"
             "  --batch B           generations per batch (default 32)\n"
             "\n"
             "The model and its sampler (the compressors table reads only --model, --threads and\n"
             "--no-cleanup):\n") +
         kModelOptionsHelp;
}
const std::string kUsage = usage();

#if XMOGEN_HAVE_TORCH

struct VariantRow {
  const char* variant;  // folder name under --variants, `xmogen train --variant` name
  const char* label;
};
const VariantRow kAblations[] = {{"no_words", "w/o word features W"},
                                 {"no_cgae", "w/o CGAE prior (T-pose token)"},
                                 {"no_morph", "w/o morph loss (AE)"},
                                 {"no_mcm", "w/o MCM guidance"},
                                 {"mardm_like", "MARDM-like baseline"}};
const VariantRow kCompressors[] = {{"ae_vq", "VQ"}, {"ae_fsq", "FSQ"}, {"ae_rvq", "RVQ"}};

// The generation table's row for --model, named for what the bundle is: an ablation's or the
// baseline's bundle gets its ablation-table label, so a MARDM-like bundle scored with --model is
// not printed as X-MoGen; another variant (a compressor, an AE budget) is X-MoGen with the
// variant's name; any other bundle is X-MoGen.
std::string modelRowLabel(const std::string& config_name) {
  const std::string variant = variantOfConfigName(config_name);
  if (variant.empty()) return "X-MoGen";
  for (const VariantRow& v : kAblations)
    if (variant == v.variant) return v.label;
  return "X-MoGen (" + variant + ")";
}

std::string trainHint(const std::string& variant, const std::filesystem::path& model,
                      const std::filesystem::path& dir) {
  return "not trained: xmogen train all --variant " + variant + " --from " + model.string() +
         " --out " + (dir / variant).string() + " --data DIR";
}

// A setting as the user would type it: 3, 2.5, 0.75 (not 3.000000).
std::string formatSetting(double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", value);
  return buf;
}

std::shared_ptr<MotionCodec> codecOf(const std::filesystem::path& dir) {
  const Bundle bundle = Bundle::open(dir);
  const ModelConfig config = bundleConfig(bundle);
  MotionAe ae(config.ae, bundle.stats());
  bundle.loadInto("ae", *ae);
  return std::make_shared<MotionCodec>(ae, bundle.stats());
}

int run(const std::vector<std::string>& argv) {
  const Args args(argv,
                  modelValueOptions({"data", "evaluator", "table", "split", "repeats", "max-texts",
                                     "variants", "json", "seed", "batch", "skeleton"}),
                  generationFlagOptions({"multimodality", "by-species"}));
  const std::string table_name = args.get("table", "generation");
  if (table_name != "generation" && table_name != "compressors" && table_name != "ablations")
    throw UsageError("--table: expected generation, compressors or ablations, got '" + table_name +
                     "'");
  const std::string split = args.get("split", "test");
  if (split != "test" && split != "test_unseen" && split != "val")
    throw UsageError("--split: expected test, test_unseen or val, got '" + split + "'");
  EvalRunOptions o;
  o.items.split = split;
  o.repeats = static_cast<int>(args.getInt("repeats", 10, 1, 1000));
  o.items.max_texts = static_cast<int>(args.getInt("max-texts", 0, 0, 100000000));
  o.items.seed = static_cast<uint64_t>(args.getInt("seed", 0, 0, 1L << 62));
  o.generation_batch = static_cast<int>(args.getInt("batch", 32, 1, 4096));
  if (args.has("multimodality")) o.multimodality_texts = 96;
  o.by_species = args.has("by-species");
  if (o.by_species && table_name == "compressors")
    throw UsageError("--by-species: expected --table generation or ablations, got compressors");
  const std::string skeleton = args.get("skeleton", "cgae");
  if (skeleton != "cgae" && skeleton != "reference")
    throw UsageError("--skeleton: expected cgae or reference, got '" + skeleton + "'");
  if (args.has("skeleton") && table_name == "compressors")
    throw UsageError(
        "--skeleton: expected --table generation or ablations (the compressors "
        "table decodes on the reference bones), got compressors");
  o.reference_skeleton = skeleton == "reference";
  const std::filesystem::path json_out = args.get("json", "");
  if (!json_out.empty() && json_out.extension() != ".json")
    throw UsageError("--json: expected a .json path, got '" + json_out.string() + "'");

  const auto start = std::chrono::steady_clock::now();
  const Dataset data = Dataset::open(args.get("data"));
  // The shipped bundles by default, wherever xmogen is run from (as generate finds its model).
  const std::string evaluator_dir =
      args.get("evaluator", (resourceDir() / "models" / "evaluator").string());
  const Evaluator evaluator = Evaluator::open(evaluator_dir);
  const std::filesystem::path model_dir =
      std::filesystem::path(args.get("model", (resourceDir() / "models" / "default").string()))
          .lexically_normal();
  const std::filesystem::path variants =
      args.has("variants") ? std::filesystem::path(args.get("variants"))
                           : std::filesystem::path(model_dir.string() + ".variants");
  const auto progress = [](const std::string& what, int done, int total) {
    std::fprintf(stderr, "\r[%d/%d] %s\033[K", done, total, what.c_str());
    std::fflush(stderr);
  };

  EvalTable table;
  if (table_name == "compressors") {
    const std::shared_ptr<MotionCodec> model_codec = codecOf(model_dir);
    // The model's AE twice: as Table 3 reads it, and decoded as generation decodes (the
    // species' skeleton, then the foot cleanup; --no-cleanup leaves it out), which is the floor
    // its decoder sets for the generation table's row.
    o.settings.foot_cleanup = !args.has("no-cleanup");
    std::vector<NamedCodec> codecs{
        {"AE (model)", model_codec, ""},
        {"AE (model), decoded as generated", model_codec, "", /*as_generated=*/true}};
    for (const VariantRow& v : kCompressors) {
      const auto dir = variants / v.variant;
      if (std::filesystem::exists(dir / "manifest.json"))
        codecs.push_back({v.label, codecOf(dir), ""});
      else
        codecs.push_back({v.label, nullptr, trainHint(v.variant, model_dir, variants)});
    }
    if (args.has("threads")) setComputeThreads(static_cast<int>(args.getInt("threads", 0, 1, 256)));
    table = evaluateCompressors(data, evaluator, codecs, o, progress);
  } else {
    const OpenedModel opened = openModel(args);
    o.settings = opened.settings;
    std::vector<NamedModel> models{
        {table_name == "ablations" ? "X-MoGen (full)" : modelRowLabel(opened.model->config().name),
         opened.model, ""}};
    if (table_name == "ablations") {
      for (const VariantRow& v : kAblations) {
        const auto dir = variants / v.variant;
        if (std::filesystem::exists(dir / "manifest.json"))
          models.push_back({v.label, XMoGenModel::open(dir), ""});
        else
          models.push_back({v.label, nullptr, trainHint(v.variant, model_dir, variants)});
      }
    }
    table = evaluateGeneration(data, evaluator, models, o, progress);
    // The settings every row was generated with, so a sweep's tables say which point they are.
    const SamplerOptions& sampler = o.settings.sampler;
    table.info["iterations"] = std::to_string(sampler.iterations);
    table.info["ode_steps"] = std::to_string(sampler.ode_steps);
    table.info["solver"] = odeSolverName(sampler.solver);
    table.info["guidance"] = formatSetting(sampler.guidance);
    table.info["temperature"] = formatSetting(sampler.temperature);
    table.info["guidance_schedule"] = guidanceScheduleName(sampler.guidance_schedule);
    table.info["foot_cleanup"] = o.settings.foot_cleanup ? "on" : "off";
    table.info["skeleton"] = skeleton;
  }
  std::fprintf(stderr, "\r\033[K");
  table.info["model"] = model_dir.string();
  table.info["evaluator"] = evaluator_dir;
  table.info["data"] = data.dir().string();
  table.info["seed"] = std::to_string(o.items.seed);
  std::printf("%s", formatEvalTable(table).c_str());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%d texts x %d repeats in %.1f s (evaluation %.1f s)%s\n", table.items, table.repeats,
              seconds, table.seconds,
              table.skipped ? (", " + std::to_string(table.skipped) +
                               " clips skipped: no caption long enough")
                                  .c_str()
                            : "");
  // R-precision draws its texts from batches of 32: fewer texts make the batch smaller and the
  // figures easier (with 3 texts Top-3 is always 1), so they are not the paper's.
  if (table.items > 0 && table.items < o.rprecision_batch)
    std::printf(
        "note: %d texts, fewer than the R-precision batch of %d: Top-1/2/3 are over batches of %d "
        "and read higher than they would on %d\n",
        table.items, o.rprecision_batch, table.items, o.rprecision_batch);
  if (!json_out.empty()) {
    writeFileAtomically(json_out, evalTableJson(table).dump(1) + "\n");
    std::printf("wrote %s\n", json_out.string().c_str());
  }
  return 0;
}

#else

int run(const std::vector<std::string>&) { throwNoModels(); }

#endif

}  // namespace

const Command kEvalCommand{"eval", "", "evaluate a model on a test split (the paper's tables)",
                           kUsage.c_str(), run};

}  // namespace xmogen::cli
