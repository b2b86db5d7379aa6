// The gen stage of the training pipeline (models/train_stage_jobs.h): the stage-2 generator
// (models/gen_training.h) on the frozen AE's latents, the frozen text tower and the frozen MCM
// of the bundle; in the same loop (and optimizer) the length estimator
// (models/length_estimator.h) on the tower's sentence features, so one stage ships both.
#include <memory>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "models/gen_training.h"
#include "models/length_estimator.h"
#include "models/text_encoder.h"
#include "models/tokenizer.h"
#include "models/train_stage_jobs.h"
#include "models/vocabulary.h"

namespace xmogen {

namespace {

// What the step reads, kept alive with the job.
struct GenState {
  std::unique_ptr<MotionData> data;
  std::unique_ptr<TransformerTextTower> tower;
  GenTrainContext ctx;
  LengthRange range;
  LengthTrainingSet lengths;
  std::unique_ptr<LengthEstimatorStep> length_step;
};

const Bundle& need(const StageInputs& in, const std::string& part) {
  if (!in.bundle || !in.bundle->hasPart(part))
    throw std::runtime_error("stage gen needs the '" + part + "' part: run `xmogen train " + part +
                             "` first");
  return *in.bundle;
}

}  // namespace

StageJob genStageJob(const StageInputs& in) {
  const ModelConfig& config = *in.config;
  auto state = std::make_shared<GenState>();
  state->data =
      std::make_unique<MotionData>(MotionData::load(*in.dataset, "train", featureStatsOf(in)));

  // Frozen upstream parts: the bundle's, or random ones for benchmarks.
  Vocabulary vocabulary = in.random_upstream
                              ? buildVocabulary(*in.dataset, config.text.min_word_count)
                              : Vocabulary::fromJson(need(in, "textenc").vocabulary().dump());
  TextEncoder encoder(config.text, vocabulary.size());
  MotionAe ae(config.ae, featureStatsOf(in));
  Mcm mcm(config.mcm, config.ae.latent);
  if (!in.random_upstream) {
    need(in, "textenc").loadInto("textenc", *encoder);
    need(in, "ae").loadInto("ae", *ae);
    need(in, "mcm").loadInto("mcm", *mcm);
  }
  freezeModule(*encoder);
  freezeModule(*ae);
  freezeModule(*mcm);
  state->tower = std::make_unique<TransformerTextTower>(
      Tokenizer(std::move(vocabulary), config.text.max_words), encoder);

  // Rank 0 initialises as one process does (every rank starts from its weights, trainer.h); the
  // others differ from here on, in dropout.
  torch::manual_seed(rankStream(in.seed, in.rank));
  XMoGenGenerator generator(config, state->tower->width());
  // The AE is frozen: every train clip's latents are computed once, for the statistics and for
  // every batch (a pure function of the bundle and the data, so --resume rebuilds the same).
  GenTrainContext& ctx = state->ctx;
  ctx.latents = clipLatents(ae, *state->data);
  const auto [mean, std] = latentStatistics(ctx.latents);
  generator->setLatentStatistics(mean, std);
  ctx.generator = generator;
  ctx.ae = ae;
  ctx.mcm = mcm;
  ctx.text = state->tower.get();
  ctx.data = state->data.get();
  ctx.plans = speciesPlans(*state->data, in.dataset->species());
  ctx.config = config;
  ctx.rng = makeGenerator(rankStream(stageSeed(in.seed, "gen"), in.rank));

  // Captions are encoded once by the frozen tower: s does not change while training.
  state->range = lengthRangeOf(*in.dataset, "train");
  state->lengths = lengthTrainingSet(*in.dataset, "train", *state->tower);
  LengthEstimatorOptions length_options;
  length_options.seed = in.seed;
  LengthEstimator length(state->tower->width(), state->range, length_options);
  at::Generator length_rng = makeGenerator(rankStream(stageSeed(in.seed, "length"), in.rank));
  state->length_step =
      std::make_unique<LengthEstimatorStep>(length, state->lengths, config.train.batch, length_rng);

  StageJob job;
  job.modules = {{"gen", generator.ptr()}, {"length", length.ptr()}};
  job.generators = {{"gen_data", ctx.rng}, {"length_data", length_rng}};
  job.samples_per_step = config.train.batch;
  job.keep_alive = state;
  job.step = [state](int step) {
    std::map<std::string, double> losses = genTrainStep(state->ctx);
    for (const auto& [name, value] : (*state->length_step)(step)) losses[name] = value;
    return losses;
  };
  job.write = [generator, length, state](BundleWriter& w) {
    w.addModule("gen", *generator);
    w.addModule("length", *length);
    w.setExtra("length_range", lengthRangeJson(state->range));
  };
  return job;
}

}  // namespace xmogen
