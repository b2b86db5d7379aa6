// `xmogen bench generate`: seconds per generated motion and the share of this machine's
// matrix-multiply peak the sampler reaches (issue 4 Speed). Weights are random (a fresh model of
// the config): speed depends on the shapes, not on what was learned, so no bundle is needed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace xmogen {

struct GenerationBenchOptions {
  std::string config = "default";
  int batch = 1;
  int frames = 196;
  int text_words = 12;  // caption length of the random text condition
  int threads = 0;      // 0: LibTorch's default
  int warmup = 1, repeats = 5;
  // Overrides of the config's sample section (0 / negative / empty: the config's value).
  int iterations = 0, ode_steps = 0;
  double guidance = -1;
  std::string solver;
};

struct GenerationBenchResult {
  int batch = 0, tokens = 0, threads = 0;
  int iterations = 0, ode_steps = 0;
  std::string solver;
  double guidance = 0;
  std::vector<double> sample_seconds;  // per timed run, the whole batch
  double median_sample_s = 0;          // whole batch
  double median_decode_s = 0;          // AE decoder, whole batch
  double seconds_per_motion = 0;       // (sample + decode) / batch
  // The fastest timed run's (sample + decode) / batch: on a shared machine the median carries
  // other processes' load, the fastest run is closest to what the code itself costs.
  double fastest_seconds_per_motion = 0;
  double flops_per_motion = 0;  // sampler, from the shapes (generation_flops.h)
  double text_flops = 0, transformer_flops = 0, head_flops = 0;
  double achieved_gflops = 0;  // sampler FLOPs / sampler time
  double peak_gflops = 0;      // measureMatmulPeak, same threads, same run
  double peak_fraction = 0;
};

GenerationBenchResult benchGenerate(const GenerationBenchOptions& options);

}  // namespace xmogen
