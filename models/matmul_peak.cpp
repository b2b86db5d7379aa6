#include "models/matmul_peak.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <vector>

namespace xmogen {

MatmulPeak measureMatmulPeak(int size, int repeats, int warmup) {
  torch::NoGradGuard no_grad;
  const auto a = torch::randn({size, size});
  const auto b = torch::randn({size, size});
  auto c = torch::empty({size, size});
  for (int i = 0; i < warmup; ++i) torch::mm_out(c, a, b);
  std::vector<double> gflops;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    torch::mm_out(c, a, b);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    gflops.push_back(2.0 * size * size * static_cast<double>(size) / s * 1e-9);
  }
  std::sort(gflops.begin(), gflops.end());
  MatmulPeak p;
  p.gflops = gflops[gflops.size() / 2];
  p.size = size;
  p.threads = at::get_num_threads();
  return p;
}

}  // namespace xmogen
