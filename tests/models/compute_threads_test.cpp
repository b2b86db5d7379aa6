// models/compute_threads.h: a thread count reaches LibTorch's pool and OpenBLAS's own.
#include "models/compute_threads.h"

#include <dlfcn.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>

namespace xmogen {
namespace {

TEST_CASE("setComputeThreads sizes LibTorch's and OpenBLAS's pools", "[models][threads]") {
  const int before = torch::get_num_threads();
  using GetThreads = int (*)();
  const auto blas_threads =
      reinterpret_cast<GetThreads>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  const bool openblas = setComputeThreads(1);
  CHECK(torch::get_num_threads() == 1);
  CHECK(openblas == (blas_threads != nullptr));
  if (!blas_threads) WARN("the loaded BLAS is not OpenBLAS: only LibTorch's pool is checked");
  if (blas_threads) {
    CHECK(blas_threads() == 1);
    setComputeThreads(2);
    CHECK(blas_threads() == 2);
  }
  setComputeThreads(0);  // at least one
  CHECK(torch::get_num_threads() == 1);
  setComputeThreads(before);
}

}  // namespace
}  // namespace xmogen
