#include "models/train_stage_jobs.h"

#include <algorithm>
#include <random>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/rng.h"
#include "models/ae_training.h"
#include "models/batch_prefetcher.h"
#include "models/cgae_training.h"
#include "models/mcm.h"
#include "models/motion_ae.h"
#include "models/motion_data.h"
#include "models/text_pretrain.h"

namespace xmogen {

namespace {

using Losses = std::map<std::string, double>;

// {"size": alpha, "neck": ..., "legs": ..., "tail": ...}
nlohmann::json bodyCueJson(const BodyCues& values) {
  nlohmann::json out = nlohmann::json::object();
  for (int d = 0; d < kNumBodyCues; ++d) out[bodyCueName(d)] = values[d];
  return out;
}

const Bundle& upstream(const StageInputs& in, const std::string& stage, const std::string& part) {
  if (!in.bundle || !in.bundle->hasPart(part))
    throw std::runtime_error("stage " + stage + " needs the '" + part +
                             "' part: run `xmogen train " + part + "` first");
  return *in.bundle;
}

// Crops of the train split for step s, drawn from stepGenerator(seed, s) on a prefetch thread.
struct CropSource {
  MotionData data;
  std::unique_ptr<BatchPrefetcher<Batch>> prefetcher;
};

std::shared_ptr<CropSource> cropSource(const StageInputs& in, const std::string& stage) {
  auto source = std::make_shared<CropSource>(
      CropSource{MotionData::load(*in.dataset, "train", featureStatsOf(in)), nullptr});
  const int window = in.config->train.window_frames;
  if (source->data.clipsWithRows(window) == 0)
    throw std::runtime_error("dataset " + in.dataset->dir().string() + ": no train clip has the " +
                             std::to_string(window) +
                             " feature rows of config.train.window_frames");
  const uint64_t seed = rankStream(stageSeed(in.seed, stage), in.rank);
  const int batch = in.config->train.batch;
  const MotionData* data = &source->data;
  source->prefetcher = std::make_unique<BatchPrefetcher<Batch>>(
      [data, seed, batch, window](int step) {
        torch::Generator g = stepGenerator(seed, step);
        return data->sampleBatch(batch, window, g);
      },
      in.steps);
  return source;
}

StageJob textencJob(const StageInputs& in) {
  torch::manual_seed(in.seed);
  auto data = std::make_shared<TextPretrainData>(prepareTextPretrain(*in.dataset, *in.config));
  TextMotionModel model(in.config->text, data->tokenizer.vocabulary().size());
  const int64_t clips = static_cast<int64_t>(data->set.ids.size());
  const int64_t batch = std::min<int64_t>(in.config->train.batch, clips);
  const uint64_t seed = stageSeed(in.seed, "textenc");
  StageJob job;
  job.modules = {{"textenc", model.ptr()}};
  job.samples_per_step = static_cast<int>(batch);
  job.keep_alive = data;
  job.step = [model, data, batch, seed, clips](int step) mutable {
    // A fresh shuffle per step from (seed, step): the batch depends on the step alone.
    std::seed_seq seq{seed, static_cast<uint64_t>(step)};
    std::mt19937_64 rng(seq);
    std::vector<int64_t> order(static_cast<size_t>(clips));
    for (int64_t i = 0; i < clips; ++i) order[static_cast<size_t>(i)] = i;
    torch::Tensor loss = textPretrainLoss(model, *data, batch, rng, order);
    loss.backward();
    return Losses{{"loss", loss.item<double>()}};
  };
  job.write = [model, data](BundleWriter& w) {
    w.addModule("textenc", *model->text_);
    w.setVocabulary(nlohmann::json::parse(data->tokenizer.vocabulary().toJson()));
  };
  return job;
}

StageJob cgaeJob(const StageInputs& in) {
  CgaeTrainingOptions options;
  options.beta = in.config->cgae.beta;
  options.seed = in.seed;
  // Species whose clips are only for the unseen-species evaluation stay out of the prior.
  std::set<std::string> unseen_ids(in.dataset->split("test_unseen").begin(),
                                   in.dataset->split("test_unseen").end());
  std::set<std::string> held_out;
  for (const ClipMeta& c : in.dataset->clips())
    if (unseen_ids.count(c.id)) held_out.insert(c.species);
  options.held_out.assign(held_out.begin(), held_out.end());
  options.use_default_held_out = false;

  Cgae model(in.config->cgae, in.seed);
  Rng prepare_rng(in.seed);
  auto set = std::make_shared<CgaeTrainingSet>(
      prepareCgaeTraining(model, in.dataset->species(), options, prepare_rng));
  const uint64_t seed = stageSeed(in.seed, "cgae");
  StageJob job;
  job.modules = {{"cgae", model.ptr()}};
  job.samples_per_step = options.batch;
  job.keep_alive = set;
  job.tune = [options](TrainLoopOptions& o) {
    // The CGAE's own schedule (cgae_training.h): no warm-up, cosine to 0.
    o.lr = {options.lr, 0, o.total_steps, 0.0};
    o.weight_decay = options.weight_decay;
    o.grad_clip = options.grad_clip;
  };
  job.step = [model, set, options, seed](int step) mutable {
    Rng rng = Rng::forStream(seed, static_cast<uint64_t>(step));
    at::Generator noise = stepGenerator(seed ^ 0x5DEECE66Dull, step);
    const CgaeStepLosses l = cgaeStepLoss(model, *set, options, rng, noise);
    l.optimised.backward();
    return Losses{{"loss", l.loss}, {"recon", l.recon}, {"kl", l.kl}, {"typical", l.typical}};
  };
  job.write = [model, set](BundleWriter& w) {
    w.addModule("cgae", *model);
    w.setExtra("cgae", {{"species", set->ids},
                        {"kernel_tau", set->kernel.tau},
                        {"kernel_shrink", set->kernel.shrink},
                        {"kernel_alphas", bodyCueJson(set->kernel.alphas)}});
  };
  return job;
}

StageJob aeJob(const StageInputs& in) {
  auto source = cropSource(in, "ae");
  torch::manual_seed(rankStream(in.seed, in.rank));  // dropout differs by rank
  MotionAe ae(in.config->ae, featureStatsOf(in));
  StageJob job;
  job.modules = {{"ae", ae.ptr()}};
  job.samples_per_step = in.config->train.batch;
  job.keep_alive = source;
  job.step = [ae, source](int step) mutable {
    const Batch batch = source->prefetcher->get(step);
    ae->train();
    const AeOutput out = ae->forward(batch.features);
    out.loss.backward();
    Losses l{{"loss", out.loss.item<double>()},
             {"recon", out.recon.item<double>()},
             {"morph", out.morph.item<double>()}};
    if (out.commitment.defined()) l["commitment"] = out.commitment.item<double>();
    l["foot"] = out.foot.item<double>();
    return l;
  };
  job.write = [ae](BundleWriter& w) { w.addModule("ae", *ae); };
  return job;
}

// The frozen AE of the bundle (random weights when benchmarking without one).
MotionAe frozenAe(const StageInputs& in, const std::string& stage) {
  MotionAe ae(in.config->ae, featureStatsOf(in));
  if (!in.random_upstream) upstream(in, stage, "ae").loadInto("ae", *ae);
  ae->eval();
  for (torch::Tensor& p : ae->parameters()) p.set_requires_grad(false);
  return ae;
}

StageJob mcmJob(const StageInputs& in) {
  auto source = cropSource(in, "mcm");
  MotionAe ae = frozenAe(in, "mcm");
  torch::manual_seed(rankStream(in.seed, in.rank));  // dropout differs by rank
  Mcm mcm = makeMcm(in.config->mcm, ae, source->data);
  StageJob job;
  job.modules = {{"mcm", mcm.ptr()}};
  job.samples_per_step = in.config->train.batch;
  job.keep_alive = source;
  job.step = [ae, mcm, source](int step) mutable {
    const Batch batch = source->prefetcher->get(step);
    torch::Tensor latents;
    {
      torch::NoGradGuard no_grad;
      latents = ae->encode(batch.features);
    }
    mcm->train();
    torch::Tensor loss = mcm->loss(latents, batch.bones);
    loss.backward();
    return Losses{{"loss", loss.item<double>()}};
  };
  job.write = [mcm](BundleWriter& w) { w.addModule("mcm", *mcm); };
  return job;
}

}  // namespace

uint64_t stageSeed(uint64_t seed, const std::string& stage) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a of the stage name, mixed with the seed
  for (char c : stage) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h ^ (seed * 0x9E3779B97F4A7C15ull);
}

uint64_t rankStream(uint64_t stream, int rank) {
  return rank == 0 ? stream : stageSeed(stream, "rank " + std::to_string(rank));
}

FeatureStats featureStatsOf(const StageInputs& in) {
  return in.stats ? *in.stats : in.dataset->readStats();
}

StageJob makeStageJob(const std::string& stage, const StageInputs& inputs) {
  if (stage == "textenc") return textencJob(inputs);
  if (stage == "cgae") return cgaeJob(inputs);
  if (stage == "ae") return aeJob(inputs);
  if (stage == "mcm") return mcmJob(inputs);
  if (stage == "gen") return genStageJob(inputs);
  throw std::invalid_argument("unknown stage '" + stage + "'");
}

}  // namespace xmogen
