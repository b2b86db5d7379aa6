// The checks a --resume makes on a checkpoint's metadata before anything is loaded.
#include "models/train_resume.h"

#include <functional>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/safetensors.h"
#include "tests/test_paths.h"

using namespace xmogen;

namespace {

std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("resume: checkpoint metadata is read whole, or refused naming the file and the key",
          "[train_resume]") {
  const std::map<std::string, std::string> meta{{"step", "40"},
                                                {"elapsed_s", "12.5"},
                                                {"bad", "4x"},
                                                {"neg", "-1"},
                                                {"huge", "99999999999999999999"},
                                                {"nan", "nan"},
                                                {"inf", "inf"},
                                                {"empty", ""}};
  CHECK(checkpointInteger(meta, "step", "c.safetensors") == 40);
  CHECK(checkpointNumber(meta, "elapsed_s", "c.safetensors") == 12.5);
  for (const char* key : {"bad", "neg", "huge", "empty"}) {
    INFO(key);
    CHECK_THAT(refusal([&] { checkpointInteger(meta, key, "c.safetensors"); }),
               Catch::Contains("c.safetensors: metadata '" + std::string(key) + "'") &&
                   Catch::Contains("expected a whole number"));
  }
  for (const char* key : {"nan", "inf", "bad"}) {
    INFO(key);
    CHECK_THAT(refusal([&] { checkpointNumber(meta, key, "c.safetensors"); }),
               Catch::Contains("metadata '" + std::string(key) + "'") &&
                   Catch::Contains("expected a finite number"));
  }
  CHECK_THAT(refusal([&] { checkpointInteger(meta, "absent", "c.safetensors"); }),
             Catch::Contains("metadata 'absent' is missing"));
}

TEST_CASE("resume: a checkpoint whose step is not a number is refused before training",
          "[train_resume]") {
  const auto dir = test::freshTempPath("train_resume_bad_step");
  std::filesystem::create_directories(dir);
  const float x = 1;
  const std::string bytes = encodeSafetensors(
      {{"w", {SafeDtype::F32, {1}, std::string_view(reinterpret_cast<const char*>(&x), 4)}}},
      {{"step", "x"}});
  writeFileAtomically(dir / "checkpoint.safetensors", bytes);
  CHECK_THAT(refusal([&] { checkResumeCheckpoint(dir, 100, {}); }),
             Catch::Contains("checkpoint.safetensors: metadata 'step' is 'x'"));
}

TEST_CASE("resume: only the same run continues: steps, and every key of its identity",
          "[train_resume]") {
  const RunIdentity run{{"config", "tiny"}, {"data", "ab12"}, {"seed", "0"}};
  std::map<std::string, std::string> meta{{"step", "50"},
                                          {"total_steps", "100"},
                                          {"run/config", "tiny"},
                                          {"run/data", "ab12"},
                                          {"run/seed", "0"}};
  CHECK(refusal([&] { checkResumeMetadata(meta, 100, run, "c.safetensors"); }).empty());
  // Another --steps is another cosine schedule.
  CHECK_THAT(refusal([&] { checkResumeMetadata(meta, 200, run, "c.safetensors"); }),
             Catch::Contains("c.safetensors") && Catch::Contains("run of 100 steps") &&
                 Catch::Contains("--steps 100"));
  CHECK_THAT(refusal([&] { checkResumeMetadata(meta, 40, run, "c.safetensors"); }),
             Catch::Contains("--steps 100"));  // the advice is the one steps count it takes
  std::map<std::string, std::string> damaged = meta;
  damaged["step"] = "150";
  CHECK_THAT(refusal([&] { checkResumeMetadata(damaged, 100, run, "c.safetensors"); }),
             Catch::Contains("past its run's 100 steps"));
  // Another dataset or seed: named, with both values.
  RunIdentity other_data = run;
  other_data["data"] = "cd34";
  CHECK_THAT(refusal([&] { checkResumeMetadata(meta, 100, other_data, "c.safetensors"); }),
             Catch::Contains("data 'ab12'") && Catch::Contains("'cd34'"));
  RunIdentity other_seed = run;
  other_seed["seed"] = "5";
  CHECK_THAT(refusal([&] { checkResumeMetadata(meta, 100, other_seed, "c.safetensors"); }),
             Catch::Contains("seed '0'") && Catch::Contains("'5'"));
  // A checkpoint that does not say (an older one) is not taken on trust.
  meta.erase("run/data");
  CHECK_THAT(refusal([&] { checkResumeMetadata(meta, 100, run, "c.safetensors"); }),
             Catch::Contains("does not record its run's data"));
}
