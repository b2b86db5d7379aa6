// Prepares the next training batch on a second thread while the current step runs, so the data
// work (cropping, encoding features, normalising, masking) overlaps LibTorch's forward/backward.
//
// Measured here (tests/models/batch_prefetcher_test.cpp "[.bench]": crops of 32 x 64 frames
// encoded by core's feature encoder, a 4-layer conv AE step; the 2-core machine shared with
// other builds, load average 5): the loader makes ~900-1300 batches/s on one thread (~1 ms),
// the step takes ~20 ms. Steps/s: 1 intra-op thread 41-64, 2 intra-op threads 5-8 (20 with
// OMP_WAIT_POLICY=PASSIVE), 1 thread + prefetch 32-44, 2 threads + prefetch 4-23. OpenMP's
// barriers stall whenever a peer thread is descheduled, so on a busy 2-core machine a second
// intra-op thread costs far more than it gives. Choice: defaultTrainThreads() (trainer.h) leaves
// one core to this prefetch thread and gives LibTorch the rest (1 intra-op thread on 2 cores);
// prefetching pays off once batch preparation is a sizeable share of a step (masking, on-the-fly
// feature encoding of long clips), and costs little when it is not.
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
