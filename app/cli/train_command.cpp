// xmogen train STAGE: one stage of the X-MoGen training pipeline (models/stage_training.h), or
// all of them in order, into a bundle folder; `train evaluator` trains the text-motion evaluator
// of the metrics (models/evaluator_training.h) into a bundle of its own.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/progress_bar.h"
#include "models/evaluator_training.h"
#include "models/stage_training.h"
#include "models/variant_training.h"

namespace xmogen::cli {

namespace {

constexpr char kUsage[] =
    "usage: xmogen train textenc|cgae|ae|mcm|gen|all --data DIR --out BUNDLE [--config NAME]\n"
    "                    [--steps N] [--resume] [--threads T] [--seed S]\n"
    "                    [--variant NAME [--from BUNDLE]]\n"
    "       xmogen train ae|mcm|gen --init BUNDLE --data DIR --out NEW [--steps N] ...\n"
    "       xmogen train evaluator --data DIR --out EVAL_BUNDLE [--config tiny|default]\n"
    "                    [--steps N] [--resume] [--threads T] [--seed S]\n"
    "\n"
    "Trains one stage of the model on the dataset DIR and writes (or updates) the bundle folder\n"
    "BUNDLE with that stage's weights; `all` runs textenc, cgae, ae, mcm, gen in order. mcm\n"
    "needs ae in the bundle, gen needs textenc, ae and mcm. Checkpoints and the JSONL log of\n"
    "each stage go to BUNDLE.runs/STAGE/ (kept out of the bundle).\n"
    "`evaluator` trains the text-motion matching model that `xmogen eval` scores with (its own\n"
    "architecture, vocabulary, normalisation and seed; configs evaluator-NAME.json) into\n"
    "EVAL_BUNDLE, with its checkpoints and log in EVAL_BUNDLE.runs/evaluator/.\n"
    "Data parallel: ae, mcm and gen also train as several processes started with torchrun's\n"
    "variables RANK, WORLD_SIZE, MASTER_ADDR and MASTER_PORT (c10d Gloo); each rank trains on\n"
    "its share of every batch and rank 0 writes the bundle (README, \"Training\").\n"
    "\n"
    "  --data DIR      dataset folder (xmogen data synth / import)\n"
    "  --out BUNDLE    bundle folder; an existing one must have the same config\n"
    "  --config NAME   tiny, default or paper (default: default); evaluator: tiny or default\n"
    "  --steps N       steps per stage (default: the config's train.STAGE_steps or, for the\n"
    "                  evaluator, train.steps)\n"
    "  --resume        continue from the stage's last checkpoint (same --threads for an exact\n"
    "                  continuation); with `all`, every stage that has a checkpoint resumes\n"
    "  --threads T     LibTorch threads (default: all cores but one, for the batch loader)\n"
    "  --seed S        seed (default 0)\n"
    "  --variant NAME  train a variant of the config (resources/configs/variants.json: no_words,\n"
    "                  no_cgae, no_morph, no_mcm, mardm_like, ae_vq, ae_fsq, ae_rvq, ae8k,\n"
    "                  ae32k, plain_ae), a config named CONFIG+NAME\n"
    "  --from BUNDLE   with --variant: copy the stages the variant does not change from this\n"
    "                  bundle of CONFIG and train only the others (`all`: only those)\n"
    "  --init BUNDLE   fine-tune: ae, mcm or gen starts from BUNDLE's weights (a bundle of\n"
    "                  CONFIG, e.g. resources/models/default) and reads DIR through BUNDLE's\n"
    "                  feature statistics; a new --out starts as a copy of BUNDLE, its species\n"
    "                  table plus DIR's new species (README, \"Fine-tuning\")\n";

std::string joinCommandLine(const std::vector<std::string>& argv) {
  std::string out = "xmogen train";
  for (const std::string& a : argv) out += " " + a;
  return out;
}

// A bar per stage, made on the first step (after a resume its rate counts from there).
struct StageBars {
  std::unique_ptr<ProgressBar> bar;
  void update(const StageProgress& p) {
    if (!bar) bar = std::make_unique<ProgressBar>("train " + p.stage, p.total_steps, p.start_step);
    bar->update(p.step, p.losses);
  }
  void finish() {
    if (bar) bar->finish();
    bar.reset();
  }
};

// `train evaluator`: one run of trainEvaluator with a progress bar.
int runEvaluator(const Args& args, const std::vector<std::string>& argv) {
  EvaluatorTrainOptions o;
  o.data = args.get("data");
  o.out = std::filesystem::path(args.get("out")).lexically_normal();
  if (!o.out.has_filename()) o.out = o.out.parent_path();  // "out/" names "out"
  o.config = args.get("config", "default");
  o.steps = static_cast<int>(args.getInt("steps", 0, 1, 100000000));
  o.threads = static_cast<int>(args.getInt("threads", 0, 1, 1024));
  o.seed = static_cast<uint64_t>(args.getInt("seed", 0, 0, 1L << 62));
  o.resume = args.has("resume");
  o.command_line = joinCommandLine(argv);
#ifdef XMOGEN_HAVE_TORCH
  std::unique_ptr<ProgressBar> bar;
  int start_step = 0, steps = 0;
  double last_loss = 0;
  char buf[64];
  trainEvaluator(o, [&](int step, int total, double loss) {
    if (!bar) {
      start_step = step - 1;
      bar = std::make_unique<ProgressBar>("train evaluator", total, start_step);
    }
    std::snprintf(buf, sizeof buf, "loss %.4g", loss);
    bar->update(step, buf);
    steps = total;
    last_loss = loss;
  });
  if (bar) bar->finish();
  std::printf("train evaluator: %d steps%s; loss %.4g -> %s (log %s)\n", steps,
              start_step > 0 ? (" (resumed at " + std::to_string(start_step) + ")").c_str() : "",
              last_loss, o.out.string().c_str(),
              (evaluatorRunDir(o.out) / "log.jsonl").string().c_str());
  std::fflush(stdout);
  return 0;
#else
  throw std::runtime_error("this xmogen was built without LibTorch (install libtorch-dev)");
#endif
}

int run(const std::vector<std::string>& argv) {
  const Args args(argv,
                  {"data", "out", "config", "steps", "threads", "seed", "variant", "from", "init"},
                  {"resume"});
  if (args.positionals().size() != 1)
    throw UsageError("expected one stage (textenc, cgae, ae, mcm, gen, all or evaluator)");
  const std::string stage = args.positionals()[0];
  if (stage == "evaluator") {
    if (args.has("init"))
      throw UsageError("--init fine-tunes ae, mcm or gen; the evaluator trains from scratch");
    return runEvaluator(args, argv);
  }
  std::vector<std::string> stages;
  if (stage == "all") {
    stages = trainStages();
  } else {
    bool known = false;
    for (const std::string& s : trainStages()) known = known || s == stage;
    if (!known)
      throw UsageError("unknown stage '" + stage +
                       "' (expected textenc, cgae, ae, mcm, gen, all or evaluator)");
    stages = {stage};
  }
  StageRunOptions o;
  o.data = args.get("data");
  o.bundle = std::filesystem::path(args.get("out")).lexically_normal();
  if (!o.bundle.has_filename()) o.bundle = o.bundle.parent_path();  // "out/" names "out"
  o.config = args.get("config", "default");
  o.steps = static_cast<int>(args.getInt("steps", 0, 1, 100000000));
  o.threads = static_cast<int>(args.getInt("threads", 0, 1, 1024));
  o.seed = static_cast<uint64_t>(args.getInt("seed", 0, 0, 1L << 62));
  o.command_line = joinCommandLine(argv);
  o.variant = args.get("variant", "");
  o.from = args.get("from", "");
  if (!o.from.empty() && o.variant.empty()) throw UsageError("--from needs --variant NAME");
  o.init = args.get("init", "");
  if (!o.init.empty()) {
    if (stage != "ae" && stage != "mcm" && stage != "gen")
      throw UsageError(
          "--init fine-tunes one stage, ae, mcm or gen, not " + stage +
          (stage == "all" ? " (fine-tune ae, then mcm, then gen, into one --out)" : ""));
    if (!o.variant.empty()) throw UsageError("--init and --variant do not go together");
  }
  const bool resume = args.has("resume");

#ifdef XMOGEN_HAVE_TORCH
  auto has_checkpoint = [&](const std::string& s) {
    return std::filesystem::exists(stageRunDir(o.bundle, s) / "checkpoint.safetensors");
  };
  if (!o.from.empty()) {
    // A variant from a trained bundle (models/variant_training.h): the stages it leaves alone
    // are copied into --out, and only the others train (`all`: exactly those).
    std::string summary;
    stages = startVariantRun(o, stage == "all" ? std::vector<std::string>{} : stages, &summary);
    if (dataParallelRank().rank == 0) std::printf("%s\n", summary.c_str());
    std::fflush(stdout);
    if (stages.empty()) return 0;
  }
  // Everything checkable is checked before the first stage writes anything.
  o.stage = stages.front();
  o.resume = resume && (stages.size() == 1 || has_checkpoint(o.stage));
  checkStageRequest(o);
  if (resume && stages.size() > 1) {
    bool any = false;
    for (const std::string& s : stages) any = any || has_checkpoint(s);
    if (!any)
      throw std::runtime_error("no stage of " + o.bundle.string() +
                               " has a checkpoint to resume from (run without --resume)");
    for (const std::string& s : stages) {
      StageRunOptions c = o;
      c.stage = s;
      if (has_checkpoint(s)) checkResumable(c);
    }
  }
  for (const std::string& s : stages) {
    o.stage = s;
    o.resume = resume && (stages.size() == 1 || has_checkpoint(s));
    StageBars bars;
    o.progress = [&](const StageProgress& p) { bars.update(p); };
    const StageRunResult r = trainStage(o);
    bars.finish();
    // Data parallel: rank 0 reports for all (it wrote the bundle and the log).
    if (dataParallelRank().rank != 0) continue;
    std::string losses;
    char buf[64];
    for (const auto& [name, value] : r.final_losses) {
      std::snprintf(buf, sizeof buf, "%.4g", value);
      losses += "  " + name + " " + buf;
    }
    if (!o.init.empty()) {
      std::string from;
      for (const std::string& name : r.initialised) from += (from.empty() ? "" : ", ") + name;
      std::printf("train %s: fine-tuned from %s (%s)\n", s.c_str(), o.init.string().c_str(),
                  from.empty() ? "no part fitted" : from.c_str());
      for (const auto& [name, why] : r.fresh)
        std::printf("train %s: %s trained from scratch: %s\n", s.c_str(), name.c_str(),
                    why.c_str());
    }
    std::printf(
        "train %s: %d steps%s;%s -> %s (log %s)\n", s.c_str(), r.steps,
        r.start_step > 0 ? (" (resumed at " + std::to_string(r.start_step) + ")").c_str() : "",
        losses.c_str(), o.bundle.string().c_str(), (r.run_dir / "log.jsonl").string().c_str());
    std::fflush(stdout);
  }
  return 0;
#else
  (void)resume;
  throw std::runtime_error("this xmogen was built without LibTorch (install libtorch-dev)");
#endif
}

}  // namespace

const Command kTrainCommand{
    "train", "", "train a model stage (or all, or the evaluator) into a bundle", kUsage, run};

}  // namespace xmogen::cli
