// Prepares the next training batch on a second thread while the current step runs, so the data
// work (cropping, normalising, masking) overlaps LibTorch's forward/backward. Measured on the
// 2-core machine (tests/models/trainer_test.cpp, "[.bench]"), see docs in the report: prefetch
// keeps both cores busy when batch preparation is a sizeable part of a step.
//
// Exact --resume needs the batch of step s to depend on s alone, not on how far a background
// thread ran ahead: `make(step)` must draw from stepGenerator(seed, step) (or be otherwise pure),
// never from a generator shared across steps.
#pragma once

#include <ATen/CPUGeneratorImpl.h>

#include <cstdint>
#include <functional>
#include <future>
#include <utility>

namespace xmogen {

// A CPU generator seeded from (seed, step) by splitmix64, independent of every other step.
inline at::Generator stepGenerator(uint64_t seed, int step) {
  uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (uint64_t(step) + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return at::make_generator<at::CPUGeneratorImpl>(z ^ (z >> 31));
}

template <typename Batch>
class BatchPrefetcher {
 public:
  using MakeBatch = std::function<Batch(int step)>;

  // Batches for steps in [0, end_step); `background` false makes every batch in the caller's
  // thread (same results, for measuring and debugging).
  BatchPrefetcher(MakeBatch make, int end_step, bool background = true)
      : make_(std::move(make)), end_step_(end_step), background_(background) {}
  ~BatchPrefetcher() {
    if (pending_.valid()) pending_.wait();
  }
  BatchPrefetcher(const BatchPrefetcher&) = delete;
  BatchPrefetcher& operator=(const BatchPrefetcher&) = delete;

  // The batch of `step`; then starts preparing step + 1. Rethrows what make() threw.
  Batch get(int step) {
    Batch batch;
    if (pending_.valid() && pending_step_ == step) {
      batch = pending_.get();
    } else {
      if (pending_.valid()) pending_.wait();  // a batch for another step: not used
      pending_ = {};
      batch = make_(step);
    }
    if (background_ && step + 1 < end_step_) {
      pending_step_ = step + 1;
      pending_ = std::async(std::launch::async, make_, step + 1);
    }
    return batch;
  }

 private:
  MakeBatch make_;
  int end_step_;
  bool background_;
  std::future<Batch> pending_;
  int pending_step_ = -1;
};

}  // namespace xmogen
