#include "models/distributed.h"

#include <cstdlib>
#include <optional>
#include <stdexcept>

#include "core/number_text.h"

#ifdef XMOGEN_HAVE_C10D
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#endif

namespace xmogen {

namespace {

int envInt(const char* name, int lo, int hi) {
  const char* v = std::getenv(name);
  if (!v || !*v) throw std::runtime_error(std::string("distributed: ") + name + " is not set");
  const std::optional<long long> x = parseWholeNumber(v);
  if (!x || *x < lo || *x > hi)
    throw std::runtime_error(std::string("distributed: ") + name + "=" + v +
                             ": expected an integer in [" + std::to_string(lo) + ", " +
                             std::to_string(hi) + "]");
  return static_cast<int>(*x);
}

// Flattens into one buffer so the ranks exchange one message per step, not one per tensor.
torch::Tensor flatten(const std::vector<torch::Tensor>& tensors) {
  std::vector<torch::Tensor> flat;
  for (const torch::Tensor& t : tensors) flat.push_back(t.reshape({-1}));
  return torch::cat(flat);
}

void unflatten(const torch::Tensor& flat, const std::vector<torch::Tensor>& dst) {
  int64_t at = 0;
  for (const torch::Tensor& t : dst) {
    t.copy_(flat.narrow(0, at, t.numel()).view_as(t));
    at += t.numel();
  }
}

}  // namespace

#ifdef XMOGEN_HAVE_C10D

struct DistributedContext::Impl {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
};

bool DistributedContext::available() { return true; }

DistributedContext::DistributedContext(int rank, int world_size, const std::string& master_addr,
                                       int master_port, std::chrono::milliseconds timeout)
    : impl_(std::make_unique<Impl>()), rank_(rank), world_size_(world_size) {
  if (world_size < 1 || rank < 0 || rank >= world_size)
    throw std::invalid_argument("distributed: rank " + std::to_string(rank) +
                                " outside world size " + std::to_string(world_size));
  const std::string where =
      "distributed: rendezvous at " + master_addr + ":" + std::to_string(master_port);
  try {
    c10d::TCPStoreOptions opts;
    opts.port = static_cast<uint16_t>(master_port);
    opts.isServer = rank == 0;
    opts.numWorkers = static_cast<size_t>(world_size);
    opts.waitWorkers = true;
    opts.timeout = timeout;
    impl_->store = c10::make_intrusive<c10d::TCPStore>(master_addr, opts);
    auto options = c10d::ProcessGroupGloo::Options::create(timeout);
    // The transport device: an interface named like torch.distributed does (GLOO_SOCKET_IFNAME),
    // loopback for a loopback master, else the address the host name resolves to.
    if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME"); ifname && *ifname)
      options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(ifname));
    else if (master_addr == "localhost" || master_addr.rfind("127.", 0) == 0)
      options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    else
      options->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    impl_->group =
        c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, rank, world_size, options);
  } catch (const std::exception& e) {
    throw std::runtime_error(where + " (rank " + std::to_string(rank) + " of " +
                             std::to_string(world_size) + ") failed: " + e.what());
  }
}

void DistributedContext::allReduceGradients(const std::vector<torch::Tensor>& parameters) {
  if (world_size_ == 1 || parameters.empty()) return;
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> grads;
  for (const torch::Tensor& p : parameters) {
    // A parameter unused this step has no gradient: give it a zero one so layouts agree.
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    grads.push_back(p.grad());
  }
  std::vector<torch::Tensor> buffer{flatten(grads)};
  impl_->group->allreduce(buffer)->wait();
  buffer[0].div_(world_size_);
  unflatten(buffer[0], grads);
}

void DistributedContext::broadcastParameters(const std::vector<torch::Tensor>& parameters) {
  if (world_size_ == 1 || parameters.empty()) return;
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> buffer{flatten(parameters)};
  c10d::BroadcastOptions opts;
  opts.rootRank = 0;
  impl_->group->broadcast(buffer, opts)->wait();
  unflatten(buffer[0], parameters);
}

void DistributedContext::barrier() {
  if (world_size_ > 1) impl_->group->barrier()->wait();
}

bool DistributedContext::allAgree(int64_t value) {
  if (world_size_ == 1) return true;
  std::vector<torch::Tensor> buffer{torch::tensor({value, -value}, torch::kInt64)};
  c10d::AllreduceOptions opts;
  opts.reduceOp = c10d::ReduceOp::MAX;
  impl_->group->allreduce(buffer, opts)->wait();
  // [max, -min]: all equal exactly when max == min.
  return buffer[0][0].item<int64_t>() == -buffer[0][1].item<int64_t>();
}

#else  // no c10d Gloo in this build

struct DistributedContext::Impl {};

bool DistributedContext::available() { return false; }

DistributedContext::DistributedContext(int rank, int world_size, const std::string& master_addr,
                                       int master_port, std::chrono::milliseconds)
    : rank_(rank), world_size_(world_size) {
  throw std::runtime_error(
      "distributed: this build has no c10d Gloo support (LibTorch's ProcessGroupGloo.hpp needs "
      "the gloo headers: install libgloo-dev and re-run cmake)");
}

void DistributedContext::allReduceGradients(const std::vector<torch::Tensor>&) {}
void DistributedContext::broadcastParameters(const std::vector<torch::Tensor>&) {}
void DistributedContext::barrier() {}
bool DistributedContext::allAgree(int64_t) { return true; }

#endif

DistributedContext::~DistributedContext() = default;

std::unique_ptr<DistributedContext> DistributedContext::fromEnvironment(
    std::chrono::milliseconds timeout) {
  const char* ws = std::getenv("WORLD_SIZE");
  if (!ws || !*ws) return nullptr;
  const int world = envInt("WORLD_SIZE", 1, 65536);
  if (world == 1) return nullptr;
  const int rank = envInt("RANK", 0, world - 1);
  const char* addr = std::getenv("MASTER_ADDR");
  if (!addr || !*addr) throw std::runtime_error("distributed: MASTER_ADDR is not set");
  const int port = envInt("MASTER_PORT", 1, 65535);
  return std::make_unique<DistributedContext>(rank, world, addr, port, timeout);
}

}  // namespace xmogen
