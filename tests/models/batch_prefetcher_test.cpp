#include "models/batch_prefetcher.h"

#include <chrono>
#include <cstdio>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "core/feature_stats.h"
#include "core/motion_features.h"
#include "core/rng.h"

using namespace xmogen;

namespace {

// A loader shaped like the motion AE's: crop 65-frame windows of joint positions from a pool of
// clips, encode them to the 76 features (core's real encoder), normalise, stack (B, 76, 64).
struct CropLoader {
  explicit CropLoader(int batch) : batch_(batch) {
    Rng rng(3);
    for (int c = 0; c < 16; ++c) {
      MotionClip clip(200 + 10 * c);
      for (int t = 0; t < clip.frames; ++t)
        for (int j = 0; j < kNumJoints; ++j)
          clip.setJoint(t, j,
                        {0.01 * t + 0.2 * std::sin(j + 0.1 * t) + 0.01 * rng.normal(),
                         0.05 * j + 0.02 * rng.normal(), 0.3 * std::cos(j) + 0.01 * rng.normal()});
      clips_.push_back(std::move(clip));
    }
    stats_.mean.fill(0.1f);
    stats_.std.fill(0.5f);
  }
  torch::Tensor make(int step) const {
    at::Generator gen = stepGenerator(17, step);
    const torch::Tensor picks = torch::randint(0, 1 << 30, {batch_, 2}, gen);
    torch::Tensor out = torch::empty({batch_, kFeatureDim, 64});
    for (int b = 0; b < batch_; ++b) {
      const MotionClip& src = clips_[picks[b][0].item<int64_t>() % clips_.size()];
      const int start = int(picks[b][1].item<int64_t>() % (src.frames - 65));
      MotionClip crop(65);
      std::copy(src.xyz.begin() + size_t(start) * kNumJoints * 3,
                src.xyz.begin() + size_t(start + 65) * kNumJoints * 3, crop.xyz.begin());
      MotionFeatures f = encodeFeatures(crop);
      stats_.normalize(f);
      out[b].copy_(torch::from_blob(f.values.data(), {64, kFeatureDim}).t());
    }
    return out;
  }
  int batch_;
  std::vector<MotionClip> clips_;
  FeatureStats stats_;
};

}  // namespace

TEST_CASE("trainer: prefetched batches equal the ones made in the caller's thread",
          "[trainer][prefetch]") {
  const CropLoader loader(4);
  BatchPrefetcher<torch::Tensor> sync([&](int s) { return loader.make(s); }, 6, false);
  BatchPrefetcher<torch::Tensor> ahead([&](int s) { return loader.make(s); }, 6, true);
  for (int s = 0; s < 6; ++s) CHECK(torch::equal(sync.get(s), ahead.get(s)));
  // Out of order (a resume jumps): still the batch of the asked step.
  CHECK(torch::equal(ahead.get(2), loader.make(2)));
  CHECK_FALSE(torch::equal(loader.make(2), loader.make(3)));
  BatchPrefetcher<int> failing(
      [](int s) -> int {
        if (s == 1) throw std::runtime_error("clip 7: bad crop");
        return s;
      },
      3);
  CHECK(failing.get(0) == 0);
  CHECK_THROWS_WITH(failing.get(1), Catch::Contains("clip 7"));
}

// Measures steps/s of a small conv AE step with the loader above, for the loader strategies
// (run by hand: xmogen_models_tests "[.bench]"). Not timed in CI.
TEST_CASE("trainer: loader strategies benchmark", "[.bench]") {
  const CropLoader loader(32);
  auto run = [&](int threads, bool prefetch, int steps) {
    torch::set_num_threads(threads);
    torch::manual_seed(1);
    torch::nn::Sequential net(
        torch::nn::Conv1d(torch::nn::Conv1dOptions(76, 128, 3).padding(1)), torch::nn::ReLU(),
        torch::nn::Conv1d(torch::nn::Conv1dOptions(128, 128, 4).stride(2).padding(1)),
        torch::nn::ReLU(),
        torch::nn::Conv1d(torch::nn::Conv1dOptions(128, 128, 4).stride(2).padding(1)),
        torch::nn::ReLU(),
        torch::nn::Upsample(torch::nn::UpsampleOptions()
                                .scale_factor(std::vector<double>{4})
                                .mode(torch::kNearest)),
        torch::nn::Conv1d(torch::nn::Conv1dOptions(128, 76, 3).padding(1)));
    torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(1e-3));
    BatchPrefetcher<torch::Tensor> batches([&](int s) { return loader.make(s); }, steps, prefetch);
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < steps; ++s) {
      const torch::Tensor x = batches.get(s);
      opt.zero_grad();
      torch::mse_loss(net->forward(x), x).backward();
      opt.step();
    }
    return steps / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  torch::set_num_threads(1);
  const auto t0 = std::chrono::steady_clock::now();
  for (int s = 0; s < 40; ++s) loader.make(s);
  const double loader_rate =
      40 / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run(2, false, 5);  // warm-up
  const double a = run(1, false, 60), b = run(2, false, 60), c = run(1, true, 60),
               d = run(2, true, 60);
  std::printf("loader alone: %.1f batches/s (32 x 64 frames, 1 thread)\n", loader_rate);
  std::printf(
      "steps/s: 1 thread sync %.1f | 2 threads sync %.1f | 1 thread + prefetch %.1f | "
      "2 threads + prefetch %.1f\n",
      a, b, c, d);
}
