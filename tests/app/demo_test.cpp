// `make demo` as a new user runs it (issue 6): scripts/demo.sh with the shipped model writes a
// .glb, .bvh, .npy and .gif per motion; each .glb passes the Khronos validator; each motion keeps
// its species' bones (MME at most 0.02 m for a species of the table, 1.3 x that for the unseen
// okapi, whose reference is the CGAE's typical okapi: the skeleton generation was given; how far
// that skeleton is from the measured okapi is the CGAE's error, reported in docs/RESULTS.md); and
// each does what its prompt says: "turns left" turns left by at least 45 degrees, "jumps" leaves
// the floor, "walks forward" travels forward more than 1 m.
#include <cstdio>
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "core/clip_io.h"
#include "core/motion_checks.h"
#include "core/motion_metrics.h"
#include "core/species_table.h"
#include "gltf_validation.h"
#include "run_command.h"
#include "test_paths.h"

namespace fs = std::filesystem;
using namespace xmogen;

namespace {

constexpr double kSeenMmeBoundM = 0.02;
constexpr double kUnseenMmeBoundM = 1.3 * kSeenMmeBoundM;

fs::path shippedModel() { return fs::path(XMOGEN_SOURCE_DIR) / "resources/models/default"; }

BoneLengths bonesOfFirstFrame(const MotionClip& clip) {
  const auto frame = clip.frame(0);
  return boneLengthsOf(frame.data());
}

}  // namespace

TEST_CASE("demo: the shipped model's motions validate, keep their bones and do what they say",
          "[demo][cli]") {
#if !XMOGEN_HAVE_TORCH
  WARN("SKIPPED: this build has no LibTorch, so no model to run the demo with");
  return;
#endif
  // The repository ships the model: its absence is a failure, not a skip.
  REQUIRE(fs::exists(shippedModel() / "manifest.json"));
  const fs::path out = test::freshTempPath("demo");
  const auto demo =
      test::runCommand("XMOGEN=" + test::xmogenExe() + " XMOGEN_DEMO_OUT=" + out.string() +
                       " XMOGEN_DEMO_THREADS=1 " + XMOGEN_SOURCE_DIR + "/scripts/demo.sh");
  INFO(demo.output);
  REQUIRE(demo.exit_code == 0);
  std::printf("%s", demo.output.c_str());
  CHECK(demo.output.find("generated in") != std::string::npos);

  for (const char* name : {"person", "tiger", "okapi"}) {
    INFO(name);
    for (const char* ext : {".glb", ".bvh", ".npy", ".gif"})
      CHECK(fs::file_size(out / (std::string(name) + ext)) > 0);
    test::validateWithKhronos(out / (std::string(name) + ".glb"));
  }

  const MotionClip person = readClipNpy(out / "person.npy");
  const MotionClip tiger = readClipNpy(out / "tiger.npy");
  const MotionClip okapi = readClipNpy(out / "okapi.npy");

  // Bones: the table's for the seen species, the CGAE's typical okapi for the unseen one.
  const double mme_person =
      meanBoneLengthError(person, builtinSpecies().at("human_adult_man").bones);
  const double mme_tiger = meanBoneLengthError(tiger, builtinSpecies().at("tiger").bones);
  const fs::path okapi_tpose = out / "okapi_tpose.npy";
  const auto tpose = test::runCommand(test::xmogenExe() + " tpose --species okapi --model " +
                                      shippedModel().string() + " --out " + okapi_tpose.string());
  INFO(tpose.output);
  REQUIRE(tpose.exit_code == 0);
  const double mme_okapi = meanBoneLengthError(okapi, bonesOfFirstFrame(readClipNpy(okapi_tpose)));
  std::printf("demo: MME person %.4f m, tiger %.4f m, okapi %.4f m\n", mme_person, mme_tiger,
              mme_okapi);
  CHECK(mme_person <= kSeenMmeBoundM);
  CHECK(mme_tiger <= kSeenMmeBoundM);
  CHECK(mme_okapi <= kUnseenMmeBoundM);

  // What the prompts asked for.
  const int person_airborne = airborneFrames(person, BodyPlan::kBiped);
  const double tiger_turn = headingChangeDeg(tiger), tiger_forward = forwardTravelM(tiger);
  const double okapi_forward = forwardTravelM(okapi);
  std::printf(
      "demo: person airborne in %d frames; tiger turned %.1f deg, travelled %.2f m "
      "forward; okapi travelled %.2f m forward\n",
      person_airborne, tiger_turn, tiger_forward, okapi_forward);
  CHECK(person_airborne > 0);  // "jumps twice"
  CHECK(tiger_turn >= 45);     // "turns left"
  CHECK(tiger_forward > 1.0);  // "walks forward"
  CHECK(okapi_forward > 1.0);  // "walks forward"
  fs::remove_all(out);
}
