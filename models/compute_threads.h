// The threads LibTorch's CPU kernels run on, and the BLAS's under them. torch::set_num_threads
// sizes ATen's intra-op pool only; Debian's LibTorch calls OpenBLAS (through libblas.so.3),
// whose own pthread pool starts one thread per core and ignores it: `--threads 1` ran every
// matmul on two threads here, and the studio's "generation leaves the UI a core" did not hold.
#pragma once

namespace xmogen {

// Sets both to n (at least 1). The BLAS's is set when the loaded BLAS is OpenBLAS (found at run
// time, so any libblas.so.3 works); returns whether it was.
bool setComputeThreads(int n);

}  // namespace xmogen
