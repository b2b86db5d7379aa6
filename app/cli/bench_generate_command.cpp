// xmogen bench generate: seconds per generated motion, FLOPs per motion and the share of the
// machine's matrix-multiply peak (models/generation_bench.h).
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#if XMOGEN_HAVE_TORCH
#include "models/generation_bench.h"
#endif

namespace xmogen::cli {

namespace {

constexpr char kUsage[] =
    "usage: xmogen bench generate [--config NAME] [--batch B] [--threads T] [--frames N]\n"
    "                             [--repeats K] [--iterations R] [--steps N] [--solver S]\n"
    "                             [--guidance W]\n"
    "\n"
    "Times the sampler (R masked iterations, the flow head's ODE, classifier-free guidance) and\n"
    "the AE decoder on a batch of B motions of N frames with random weights of the config,\n"
    "prints the median seconds per motion after a warm-up run, the FLOPs per motion counted\n"
    "from the shapes, and what share of this machine's matrix-multiply FLOP/s (measured in the\n"
    "same run, same threads) the sampler reaches.\n"
    "\n"
    "  --config NAME   tiny, default or paper (default: default)\n"
    "  --batch B       motions per generation (default 1)\n"
    "  --threads T     LibTorch threads (default: all cores)\n"
    "  --frames N      frames per motion (default 196)\n"
    "  --repeats K     timed runs (default 5)\n"
    "  --iterations R, --steps N, --solver euler|heun, --guidance W: override the config\n";

int run(const std::vector<std::string>& argv) {
  const Args args(argv,
                  {"config", "batch", "threads", "frames", "repeats", "iterations", "steps",
                   "solver", "guidance"},
                  {});
  if (!args.positionals().empty())
    throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
#if XMOGEN_HAVE_TORCH
  GenerationBenchOptions o;
  o.config = args.get("config", "default");
  o.batch = static_cast<int>(args.getInt("batch", 1, 1, 4096));
  o.threads = static_cast<int>(args.getInt("threads", 0, 1, 256));
  o.frames = static_cast<int>(args.getInt("frames", 196, 4, 100000));
  o.repeats = static_cast<int>(args.getInt("repeats", 5, 1, 1000));
  o.iterations = static_cast<int>(args.getInt("iterations", 0, 1, 1000));
  o.ode_steps = static_cast<int>(args.getInt("steps", 0, 1, 1000));
  o.solver = args.get("solver", "");
  if (!o.solver.empty() && o.solver != "euler" && o.solver != "heun")
    throw UsageError("--solver expects euler or heun, got '" + o.solver + "'");
  o.guidance = args.getDouble("guidance", -1);
  const GenerationBenchResult r = benchGenerate(o);
  std::printf(
      "config %s, batch %d, %d threads, %d frames (%d tokens), R=%d, N=%d %s, guidance %g\n",
      o.config.c_str(), r.batch, r.threads, o.frames, r.tokens, r.iterations, r.ode_steps,
      r.solver.c_str(), r.guidance);
  std::printf("sampler: median %.4f s per batch over %zu runs; AE decode %.4f s per batch\n",
              r.median_sample_s, r.sample_seconds.size(), r.median_decode_s);
  std::printf("seconds per motion: %.4f (sampler + decode; fastest run %.4f)\n",
              r.seconds_per_motion, r.fastest_seconds_per_motion);
  std::printf("FLOPs per motion: %.3f GFLOP (text %.3f, transformer %.3f, head %.3f)\n",
              r.flops_per_motion / 1e9, r.text_flops / 1e9, r.transformer_flops / 1e9,
              r.head_flops / 1e9);
  std::printf("sampler reaches %.2f GFLOP/s = %.1f%% of the measured matmul peak %.2f GFLOP/s\n",
              r.achieved_gflops, 100.0 * r.peak_fraction, r.peak_gflops);
  return 0;
#else
  throw std::runtime_error("this xmogen was built without LibTorch (install libtorch-dev)");
#endif
}

}  // namespace

const Command kBenchGenerateCommand{
    "bench", "generate", "time text -> motion generation against the matmul peak", kUsage, run};

}  // namespace xmogen::cli
