// Data-parallel training with c10d Gloo: two ranks as two processes on loopback.
#include "models/distributed.h"

#include <cstdlib>
#include <filesystem>

#include <catch2/catch.hpp>

#include "models/tensor_file.h"
#include "models/trainer.h"
#include "tests/models/child_process.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

constexpr int kDdpSteps = 8;
constexpr int kBatchPerRank = 8;

// Step s uses rows [s*B*W, (s+1)*B*W) of a fixed data set; rank r takes its B rows of them.
// With equal shares, the mean of the ranks' mean losses is the combined batch's mean loss, so the
// averaged gradient equals the single-process gradient.
TensorMap trainDdp(DistributedContext* dist, int world, int seed, const fs::path& dir) {
  torch::set_num_threads(1);
  torch::manual_seed(seed);  // different per rank: the broadcast must align the weights
  auto net =
      torch::nn::Sequential(torch::nn::Linear(3, 16), torch::nn::Tanh(), torch::nn::Linear(16, 1));
  torch::manual_seed(1234);
  const torch::Tensor x = torch::randn({kDdpSteps * kBatchPerRank * 2, 3});
  const torch::Tensor y = x.sum(1, true).sin();
  const int rank = dist ? dist->rank() : 0;
  const int share = kBatchPerRank * 2 / world;

  TrainLoopOptions o;
  o.total_steps = kDdpSteps;
  o.lr = {5e-2, 2, kDdpSteps, 0.0};
  o.grad_clip = 0.5;  // clipping acts on the averaged gradient, as in one process
  o.run_dir = dir;
  o.distributed = dist;
  o.log_every = 4;
  TrainLoop loop(o);
  loop.addModule("net", net.ptr());
  loop.run([&](int step) {
    const int begin = step * kBatchPerRank * 2 + rank * share;
    const torch::Tensor loss =
        torch::mse_loss(net->forward(x.narrow(0, begin, share)), y.narrow(0, begin, share));
    loss.backward();
    return std::map<std::string, double>{{"loss", loss.item<double>()}};
  });
  return moduleTensors(*net);
}

}  // namespace

TEST_CASE("trainer: data-parallel rank child", "[.ddp_child]") {
  const char* out = std::getenv("XMOGEN_DDP_OUT");
  if (!out) return;
  auto dist = DistributedContext::fromEnvironment();
  REQUIRE(dist);
  const fs::path dir = fs::path(out) / ("rank" + std::to_string(dist->rank()));
  const TensorMap w = trainDdp(dist.get(), dist->worldSize(), 100 + dist->rank(), dir);
  saveTensors(fs::path(out) / ("weights" + std::to_string(dist->rank()) + ".safetensors"), w);
  dist->barrier();
}

TEST_CASE("trainer: data-parallel c10d Gloo, 2 ranks equal one process on the combined batch",
          "[trainer][distributed]") {
  if (!DistributedContext::available()) {
    WARN("SKIPPED: built without the gloo headers (libgloo-dev); c10d Gloo unavailable");
    return;
  }
  const fs::path out = fs::temp_directory_path() / "xmogen_ddp_test";
  fs::remove_all(out);
  fs::create_directories(out);
  const std::string port = std::to_string(test::freeLoopbackPort());
  std::vector<pid_t> ranks;
  for (int r = 0; r < 2; ++r)
    ranks.push_back(
        test::spawnSelf("trainer: data-parallel rank child", {{"RANK", std::to_string(r)},
                                                              {"WORLD_SIZE", "2"},
                                                              {"MASTER_ADDR", "127.0.0.1"},
                                                              {"MASTER_PORT", port},
                                                              {"XMOGEN_DDP_OUT", out.string()}}));
  for (pid_t p : ranks) CHECK(test::waitChild(p) == 0);
  const TensorMap single = trainDdp(nullptr, 1, 100, out / "single");
  const TensorMap r0 = loadTensors(out / "weights0.safetensors");
  const TensorMap r1 = loadTensors(out / "weights1.safetensors");
  double rank_diff = 0, single_diff = 0, moved = 0;
  torch::manual_seed(100);
  auto init =
      torch::nn::Sequential(torch::nn::Linear(3, 16), torch::nn::Tanh(), torch::nn::Linear(16, 1));
  const TensorMap start = moduleTensors(*init);
  for (const auto& [name, t] : single) {
    rank_diff = std::max(rank_diff, (r0.at(name) - r1.at(name)).abs().max().item<double>());
    single_diff = std::max(single_diff, (r0.at(name) - t).abs().max().item<double>());
    moved = std::max(moved, (t - start.at(name)).abs().max().item<double>());
  }
  WARN("c10d Gloo 2 ranks: rank0 vs rank1 " << rank_diff << ", vs one process " << single_diff
                                            << " (weights moved " << moved << ")");
  CHECK(rank_diff == 0);
  CHECK(single_diff <= 1e-5);
  CHECK(moved > 1e-2);  // training really changed the weights
  fs::remove_all(out);
}
