#include "models/generation_bench.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "core/median.h"
#include "core/species_table.h"
#include "models/compute_threads.h"
#include "models/generation_flops.h"
#include "models/generator.h"
#include "models/matmul_peak.h"
#include "models/model_config.h"
#include "models/motion_ae.h"
#include "models/sampler.h"

namespace xmogen {

namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

GenerationBenchResult benchGenerate(const GenerationBenchOptions& o) {
  if (o.batch < 1 || o.frames < 4 || o.text_words < 1 || o.repeats < 1 || o.warmup < 0)
    throw std::invalid_argument(
        "bench generate: batch >= 1, frames >= 4, text words >= 1, repeats >= 1 expected");
  if (o.threads > 0) setComputeThreads(o.threads);
  ModelConfig config = builtinModelConfig(o.config);
  if (o.iterations > 0) config.sample.iterations = o.iterations;
  if (o.ode_steps > 0) config.sample.ode_steps = o.ode_steps;
  if (o.guidance >= 0) config.sample.guidance = o.guidance;
  if (!o.solver.empty()) config.sample.solver = o.solver;

  torch::manual_seed(0);
  const int64_t text_width = config.text.width;
  XMoGenGenerator generator(config, text_width);
  generator->eval();
  FeatureStats stats;
  stats.std.fill(1.0f);
  MotionAe ae(config.ae, stats);
  ae->eval();

  GenerationBenchResult r;
  r.batch = o.batch;
  r.tokens = (o.frames + 3) / 4;
  r.threads = torch::get_num_threads();
  r.iterations = config.sample.iterations;
  r.ode_steps = config.sample.ode_steps;
  r.solver = config.sample.solver;
  r.guidance = config.sample.guidance;

  SampleRequests requests;
  requests.tokens.assign(static_cast<size_t>(o.batch), r.tokens);
  requests.tpose = torch::randn({o.batch, kNumJoints, 3});
  requests.text.sentence = torch::randn({o.batch, text_width});
  requests.text.words = torch::randn({o.batch, o.text_words, text_width});
  requests.text.padding = torch::zeros({o.batch, o.text_words}, torch::kBool);
  const Sampler sampler(generator, SamplerOptions::fromConfig(config.sample));

  std::vector<double> decode_seconds;
  for (int run = 0; run < o.warmup + o.repeats; ++run) {
    auto start = std::chrono::steady_clock::now();
    const SampleResult result = sampler.sample(requests);
    const double sample_s = secondsSince(start);
    start = std::chrono::steady_clock::now();
    {
      c10::InferenceMode guard;
      ae->decode(result.latents);
    }
    const double decode_s = secondsSince(start);
    if (run < o.warmup) continue;
    r.sample_seconds.push_back(sample_s);
    decode_seconds.push_back(decode_s);
  }
  r.median_sample_s = median(r.sample_seconds);
  r.median_decode_s = median(decode_seconds);
  r.seconds_per_motion = (r.median_sample_s + r.median_decode_s) / o.batch;
  r.fastest_seconds_per_motion = 1e300;
  for (size_t i = 0; i < r.sample_seconds.size(); ++i)
    r.fastest_seconds_per_motion =
        std::min(r.fastest_seconds_per_motion, (r.sample_seconds[i] + decode_seconds[i]) / o.batch);

  const GenerationFlops flops =
      generationFlopsBreakdown(config, r.tokens, o.text_words, text_width);
  r.text_flops = flops.text;
  r.transformer_flops = flops.transformer;
  r.head_flops = flops.head;
  r.flops_per_motion = flops.total();
  r.achieved_gflops = r.flops_per_motion * o.batch / r.median_sample_s / 1e9;
  r.peak_gflops = measureMatmulPeak().gflops;
  r.peak_fraction = r.achieved_gflops / r.peak_gflops;
  return r;
}

}  // namespace xmogen
