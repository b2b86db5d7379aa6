// Hidden benchmark (not run by CTest): seconds per AE and MCM training step at the tiny and
// default sizes. Run: [XMOGEN_THREADS=2] xmogen_models_tests "[.bench]"
#include <chrono>
#include <cstdlib>

#include <catch2/catch.hpp>

#include "models/ae_test_helpers.h"
#include "models/ae_test_zoo.h"
#include "models/ae_training.h"

using namespace xmogen;

TEST_CASE("ae bench: seconds per training step at tiny and default sizes", "[.bench]") {
  const Dataset& zoo = test::aeTestZoo();
  const MotionData train = MotionData::load(zoo, "train", zoo.readStats());
  // XMOGEN_THREADS=N measures with N intra-op threads (the tests pin 1).
  if (const char* t = std::getenv("XMOGEN_THREADS")) torch::set_num_threads(std::atoi(t));
  for (const char* name : {"tiny", "default"}) {
    const ModelConfig c = builtinModelConfig(name);
    torch::manual_seed(0);
    MotionAe ae(c.ae, train.stats());
    const int steps = std::string(name) == "tiny" ? 40 : 8;
    trainMotionAe(ae, train, c.train, 2, 0);  // warm-up
    const TrainHistory h = trainMotionAe(ae, train, c.train, steps, 0);
    Mcm mcm = makeMcm(c.mcm, ae, train);
    const TrainHistory m = trainMcm(mcm, ae, train, c.train, steps, 0);
    WARN(name << " (threads " << torch::get_num_threads() << ", batch " << c.train.batch
              << ", window " << c.train.window_frames << "): AE " << h.seconds_per_step
              << " s/step, MCM " << m.seconds_per_step << " s/step");
  }
}
