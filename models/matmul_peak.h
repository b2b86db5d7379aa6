// What this machine's matrix multiply can do: the yardstick `xmogen bench generate` divides its
// achieved FLOP/s by (issue 4: at batch 32, at least 40% of the measured peak).
#pragma once

namespace xmogen {

struct MatmulPeak {
  double gflops = 0;  // median of the timed runs
  int size = 0;       // square matrix size used
  int threads = 0;    // LibTorch intra-op threads during the measurement
};

// Times float32 (size x size) @ (size x size) products with the current LibTorch thread count:
// `warmup` untimed runs, then the median of `repeats` timed ones (2 n^3 FLOPs each).
MatmulPeak measureMatmulPeak(int size = 1024, int repeats = 7, int warmup = 2);

}  // namespace xmogen
