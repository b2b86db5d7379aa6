#include "models/compute_threads.h"

#include <dlfcn.h>
#include <torch/torch.h>

#include <algorithm>

namespace xmogen {

bool setComputeThreads(int n) {
  n = std::max(1, n);
  torch::set_num_threads(n);
  // Looked up, not linked: libblas.so.3 may be OpenBLAS, the reference BLAS or another.
  using SetThreads = void (*)(int);
  const auto set_blas =
      reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (!set_blas) return false;
  set_blas(n);
  return true;
}

}  // namespace xmogen
