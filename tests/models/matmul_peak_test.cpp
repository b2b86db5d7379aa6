#include "models/matmul_peak.h"

#include <torch/torch.h>

#include <catch2/catch.hpp>

using namespace xmogen;

TEST_CASE("matmul peak: a finite, plausible figure for the current thread count", "[bench]") {
  const MatmulPeak p = measureMatmulPeak(256, 3, 1);
  CHECK(p.size == 256);
  CHECK(p.threads == at::get_num_threads());
  // Any machine that builds this does more than 0.1 GFLOP/s and less than an exaflop.
  CHECK(p.gflops > 0.1);
  CHECK(p.gflops < 1e9);
}
