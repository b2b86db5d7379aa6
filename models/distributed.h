// Data-parallel training on PyTorch's own distributed engine (DESIGN §8): a c10d ProcessGroupGloo
// over a TCPStore rendezvous, configured from the variables torchrun sets (RANK, WORLD_SIZE,
// MASTER_ADDR, MASTER_PORT). Each rank computes gradients on its share of the batch; the loop
// averages them across ranks before clipping and the optimizer step, so every rank applies the
// same update and the weights stay identical.
//
// Built only when the Gloo headers (Debian's libgloo-dev) are present: LibTorch's c10d headers
// include <gloo/...>. Without them fromEnvironment() refuses a WORLD_SIZE above 1 with a message
// saying so; single-process training is unaffected.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace xmogen {

class DistributedContext {
 public:
  // Rank 0 hosts the TCPStore at master_addr:master_port; the others connect to it. Blocks until
  // every rank has joined or `timeout` passes (then throws naming the address).
  DistributedContext(int rank, int world_size, const std::string& master_addr, int master_port,
                     std::chrono::milliseconds timeout = std::chrono::seconds(60));
  ~DistributedContext();

  // Null when WORLD_SIZE is unset or 1. Throws naming the variable when one is missing or out of
  // range, and when this build has no c10d Gloo support.
  // `timeout` is the rendezvous's and every collective's (torch.distributed's default is 30 min).
  static std::unique_ptr<DistributedContext> fromEnvironment(
      std::chrono::milliseconds timeout = std::chrono::seconds(60));
  // Whether this build links c10d's Gloo process group.
  static bool available();

  int rank() const { return rank_; }
  int worldSize() const { return world_size_; }

  // Averages the gradients over ranks in one coalesced all-reduce. A parameter without a
  // gradient on this rank counts as zero, so every rank sends the same layout.
  void allReduceGradients(const std::vector<torch::Tensor>& parameters);
  // Copies rank 0's values into every rank's parameters (used before the first step).
  void broadcastParameters(const std::vector<torch::Tensor>& parameters);
  void barrier();
  // Whether every rank passed the same `value` (one all-reduce of its maximum and minimum); every
  // rank gets the same answer, so all of them can refuse together.
  bool allAgree(int64_t value);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int rank_ = 0, world_size_ = 1;
};

}  // namespace xmogen
