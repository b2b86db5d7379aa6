// ui/studio_ui.h driven headless (ui/headless_host.h: ImGui with no platform backend, drawn
// offscreen through EGL), input injected as the GLFW backend feeds it; the assertions are on
// the document.
#include "ui/studio_ui.h"

#include <chrono>
#include <thread>

#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/bones_file.h"
#include "core/motion_metrics.h"
#include "core/project_autosave.h"
#include "studio_fixtures.h"
#include "ui/key_codes.h"

namespace xmogen::ui {
namespace {

namespace keys = xmogen::ui::keys;

// Where the prompt field is: the first widget of the Prompt panel.
constexpr float kPromptX = 170, kPromptY = 50;

TEST_CASE("typing a prompt and pressing Ctrl+Enter creates a take", "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_ui_generate");
  std::filesystem::create_directories(dir);
  // A bundle whose guidance is not the studio's former constant 3: the Prompt panel starts at
  // the bundle's value, and the take records it.
  const double bundle_guidance = 2.5;
  StudioController controller(test::openShippedModelWithGuidance(dir / "model", bundle_guidance),
                              dir / "p.json");
  REQUIRE(controller.service()->defaultGuidance() == bundle_guidance);
  HeadlessStudio studio(controller, 1280, 800);
  studio.ui().request().frames = 40;
  CHECK(studio.ui().request().guidance == bundle_guidance);
  studio.frames(2);
  studio.click(kPromptX, kPromptY);
  studio.type("a person walks forward");
  studio.press(keys::kEnter, /*ctrl=*/true);
  CHECK(studio.ui().request().prompt == "a person walks forward");  // no new line added
  // The generation runs on the job thread; frames keep coming meanwhile (paced like a display,
  // so the test does not spend the cores on frames).
  int frames_while_busy = 0;
  for (; frames_while_busy < 2000 && controller.busy(); ++frames_while_busy) {
    studio.frame();
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  CHECK(frames_while_busy > 0);
  controller.waitForJobs();
  studio.frame();
  INFO((controller.messages().empty() ? "" : controller.messages().back()));
  REQUIRE(controller.project().takes.size() == 1);
  const Take& take = controller.project().takes[0];
  CHECK(take.prompt == "a person walks forward");
  CHECK(take.origin == TakeOrigin::kGenerated);
  CHECK(take.frames() == 40);
  CHECK(take.guidance == bundle_guidance);
  CHECK(controller.project().selected_take == take.id);
  CHECK(studio.ui().shownTake() == take.id);
  // Every generation is autosaved.
  CHECK(std::filesystem::exists(autosavePathFor(dir / "p.json")));
  std::filesystem::remove_all(dir);
}

TEST_CASE("Space while typing inserts a space and does not play", "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_ui_space");
  StudioController controller(nullptr, test::writeProjectOf(dir, 1));
  controller.open(dir / "project.json");
  HeadlessStudio studio(controller);
  studio.frames(2);
  studio.click(kPromptX, kPromptY);
  studio.type("a");
  // GLFW reports a key and a character for Space: both, as the window would.
  studio.key(keys::kSpace, true);
  studio.type(" ");
  studio.key(keys::kSpace, false);
  studio.type("b");
  CHECK(studio.ui().request().prompt == "a b");
  CHECK_FALSE(controller.playback.playing());
  // Out of the text field (a click in the viewport), Space plays.
  const UiRect v = studio.ui().viewportRect();
  studio.click(v.x + v.w / 2, v.y + v.h / 2);
  studio.press(keys::kSpace);
  CHECK(controller.playback.playing());
  studio.press(keys::kSpace);
  CHECK_FALSE(controller.playback.playing());
  std::filesystem::remove_all(dir);
}

TEST_CASE("arrows step the playhead, Shift+arrows and Home/End jump", "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_ui_arrows");
  StudioController controller(nullptr, test::writeProjectOf(dir, 1, 50));
  controller.open(dir / "project.json");
  HeadlessStudio studio(controller);
  studio.frames(2);
  // The 3-D view is redrawn only when what it shows changes.
  const uint64_t redraws = studio.ui().viewRedraws();
  studio.frames(5);
  CHECK(studio.ui().viewRedraws() == redraws);
  studio.press(keys::kRight);
  CHECK(studio.ui().viewRedraws() == redraws + 1);
  studio.press(keys::kRight);
  CHECK(controller.playback.frame() == 2);
  studio.press(keys::kLeft);
  CHECK(controller.playback.frame() == 1);
  studio.press(keys::kRight, false, /*shift=*/true);
  CHECK(controller.playback.frame() == 49);
  studio.press(keys::kHome);
  CHECK(controller.playback.frame() == 0);
  studio.press(keys::kEnd);
  CHECK(controller.playback.frame() == 49);
  std::filesystem::remove_all(dir);
}

TEST_CASE("another take's picture is spread over frames and ends as the picture drawn whole",
          "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_ui_progressive");
  // Take 1 a tiger, take 2 a person: two pictures that differ everywhere the figure is.
  Project project;
  project.add(test::restTake("tiger", 40));
  Take person = test::restTake("person", 40, 1);
  {
    const Species& s = builtinSpecies().at("human_adult_man");
    const auto pose = restPose(s.plan, s.bones);
    auto clip = std::make_shared<MotionClip>(40);
    for (int t = 0; t < 40; ++t)
      for (int j = 0; j < kNumJoints; ++j) clip->setJoint(t, j, pose[j]);
    person.species = s.id;
    person.motion = clip;
  }
  project.add(person);
  project.selected_take = 1;
  std::filesystem::create_directories(dir);
  saveProject(dir / "project.json", project);
  StudioController controller(nullptr, dir / "project.json");
  controller.open(dir / "project.json");
  HeadlessStudio studio(controller);
  studio.frames(3);
  const RgbImage tiger_before = studio.screenshot();
  const uint64_t redraws = studio.ui().viewRedraws();
  controller.selectTake(2);
  studio.frame();
  // One frame later the new picture is not done (a band is at most an eighth of it before
  // anything was measured): the tiger's picture stands in, whole.
  CHECK(studio.ui().viewRedraws() == redraws);
  const RgbImage stand_in = studio.screenshot();
  int frames = 1;
  while (studio.ui().viewRedraws() == redraws && frames < 300) {
    studio.frame();
    ++frames;
  }
  INFO("frames until take 2 was drawn: " << frames);
  REQUIRE(studio.ui().viewRedraws() == redraws + 1);
  CHECK(frames >= 2);
  CHECK(frames <= render::ProgressiveView::kMaxBands);
  studio.frames(3);
  CHECK(studio.ui().viewRedraws() == redraws + 1);  // complete: nothing more to draw
  const RgbImage spread = studio.screenshot();
  controller.selectTake(1);
  studio.frames(300);
  const RgbImage tiger = studio.screenshot();

  // A studio that opens with take 2 selected draws it whole in its first frame (a copy: one
  // studio per project file, and the first still has it open).
  std::filesystem::copy_file(dir / "project.json", dir / "copy.json");
  StudioController direct_controller(nullptr, dir / "copy.json");
  direct_controller.open(dir / "copy.json");
  direct_controller.selectTake(2);
  HeadlessStudio direct(direct_controller);
  direct.frames(3);
  const RgbImage whole = direct.screenshot();
  const UiRect v = studio.ui().viewportRect();
  const auto viewDifference = [&](const RgbImage& a, const RgbImage& b) {
    double total = 0;
    long n = 0;
    for (int y = static_cast<int>(v.y) + 40; y < v.y + v.h - 40; ++y)
      for (int x = static_cast<int>(v.x); x < v.x + v.w; ++x, ++n) {
        const Rgb p = a.at(x, y), q = b.at(x, y);
        total += std::abs(p.r - q.r) + std::abs(p.g - q.g) + std::abs(p.b - q.b);
      }
    return total / (3.0 * n);
  };
  CHECK(viewDifference(spread, whole) < 0.5);
  CHECK(viewDifference(stand_in, tiger_before) < 0.5);  // the old picture, untouched
  CHECK(viewDifference(tiger, whole) > 2);  // the comparison can tell the two takes apart
  std::filesystem::remove_all(dir);
}

TEST_CASE("dragging on the timeline sets the mask, a click on the ruler scrubs", "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_ui_mask");
  StudioController controller(nullptr, test::writeProjectOf(dir, 1, 80));
  controller.open(dir / "project.json");
  HeadlessStudio studio(controller);
  studio.frames(3);
  const UiRect tracks = studio.ui().timelineTracksRect();
  const float y = tracks.y + 12;  // the first track's row
  studio.drag(studio.ui().timelineX(10.2), y, studio.ui().timelineX(30.2), y);
  REQUIRE(controller.project().mask.has_value());
  CHECK(controller.project().mask->take == 1);
  CHECK(controller.project().mask->begin == 10);
  CHECK(controller.project().mask->end == 30);
  // Undo takes the mask away again.
  studio.press(keys::kZ, /*ctrl=*/true);
  CHECK_FALSE(controller.project().mask.has_value());
  // The ruler scrubs.
  studio.click(studio.ui().timelineX(42.5), tracks.y - 8);
  CHECK(controller.playback.frame() == 42);
  std::filesystem::remove_all(dir);
}

TEST_CASE("Ctrl+Z restores the previous take and Ctrl+Shift+Z brings the next back",
          "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_ui_undo");
  StudioController controller(nullptr, test::writeProjectOf(dir, 2));
  controller.open(dir / "project.json");
  HeadlessStudio studio(controller);
  studio.frames(2);
  // Click take 2 on the second track: it becomes the selected take.
  const UiRect tracks = studio.ui().timelineTracksRect();
  studio.click(studio.ui().timelineX(5), tracks.y + 26 + 12);
  REQUIRE(controller.project().selected_take == 2);
  studio.press(keys::kZ, true);
  CHECK(controller.project().selected_take == 1);
  studio.press(keys::kZ, true, true);
  CHECK(controller.project().selected_take == 2);
  // Ctrl+S saves: the project on disk now has take 2 selected and the window is clean.
  studio.press(keys::kS, true);
  controller.flushWrites();
  CHECK_FALSE(controller.history().dirty());
  CHECK(loadProject(dir / "project.json").selected_take == 2);
  std::filesystem::remove_all(dir);
}

TEST_CASE("after a crash the studio offers the autosave, and Recover restores it", "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_ui_recover");
  const auto project = test::writeProjectOf(dir, 1);
  test::crashWithAutosave(project, TakeStatus::kRejected);
  StudioController controller(nullptr, project);
  controller.open(project);
  HeadlessStudio studio(controller);
  studio.frames(2);
  REQUIRE(studio.ui().recoveryOffer().has_value());
  // While the prompt is open, no shortcut reaches the document behind it: Ctrl+S would save
  // over (and discard) the autosave on offer, Space would play.
  studio.press(keys::kS, /*ctrl=*/true);
  studio.press(keys::kSpace);
  controller.flushWrites();  // a save that got through would have removed it by now
  CHECK(std::filesystem::exists(autosavePathFor(project)));
  CHECK_FALSE(controller.playback.playing());
  CHECK(controller.project().takes[0].status == TakeStatus::kNew);
  studio.ui().answerRecovery(true);
  studio.frames(2);
  CHECK_FALSE(studio.ui().recoveryOffer().has_value());
  CHECK(controller.project().takes[0].status == TakeStatus::kRejected);
  CHECK(controller.history().dirty());
  std::filesystem::remove_all(dir);
}

TEST_CASE("declining the recovery keeps the autosave aside, never overwritten", "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_ui_decline");
  const auto project = test::writeProjectOf(dir, 1);
  test::crashWithAutosave(project, TakeStatus::kRejected);
  StudioController controller(nullptr, project);
  controller.open(project);
  HeadlessStudio studio(controller);
  studio.frames(2);
  REQUIRE(studio.ui().recoveryOffer().has_value());
  studio.ui().answerRecovery(false);
  auto declined = autosavePathFor(project);
  declined += ".declined";
  REQUIRE(std::filesystem::exists(declined));
  CHECK(loadProject(declined).takes[0].status == TakeStatus::kRejected);
  // New work autosaves beside it without touching it.
  controller.setStatus(1, TakeStatus::kAccepted);
  controller.autosaveNow();
  controller.flushWrites();
  CHECK(loadProject(declined).takes[0].status == TakeStatus::kRejected);
  CHECK(loadProject(autosavePathFor(project)).takes[0].status == TakeStatus::kAccepted);
  std::filesystem::remove_all(dir);
}

TEST_CASE("a project opened later offers its own crash autosave before anything keeps it aside",
          "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_ui_recover_after_open");
  const auto a = test::writeProjectOf(dir / "a", 1), b = test::writeProjectOf(dir / "b", 2);
  test::crashWithAutosave(b, TakeStatus::kRejected);
  StudioController controller(nullptr, a);
  controller.open(a);
  HeadlessStudio studio(controller);
  studio.frames(2);
  CHECK_FALSE(studio.ui().recoveryOffer().has_value());  // a has none
  controller.open(b);
  studio.frames(2);
  // Before, only the first frame asked: b's autosave went to .declined at its first autosave.
  REQUIRE(studio.ui().recoveryOffer().has_value());
  CHECK(*studio.ui().recoveryOffer() == autosavePathFor(b));
  studio.ui().answerRecovery(true);
  studio.frames(2);
  CHECK(controller.project().takes[0].status == TakeStatus::kRejected);
  std::filesystem::remove_all(dir);
}

TEST_CASE("opening the open project again asks about the autosave its changes went to",
          "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_ui_reopen");
  const auto project = test::writeProjectOf(dir, 1);
  StudioController controller(nullptr, project);
  controller.open(project);
  HeadlessStudio studio(controller);
  studio.frames(2);
  CHECK_FALSE(studio.ui().recoveryOffer().has_value());
  controller.setStatus(1, TakeStatus::kRejected);
  controller.open(project);  // the unsaved change goes to the autosave first
  studio.frames(2);
  REQUIRE(studio.ui().recoveryOffer().has_value());
  studio.ui().answerRecovery(true);
  studio.frames(2);
  CHECK(controller.project().takes[0].status == TakeStatus::kRejected);
  std::filesystem::remove_all(dir);
}

TEST_CASE("an unanswered autosave of an earlier session is kept aside by the first autosave",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_ui_unanswered");
  const auto project = test::writeProjectOf(dir, 1);
  test::crashWithAutosave(project, TakeStatus::kRejected);
  StudioController headless(nullptr, project);  // a script run: nobody answers
  headless.open(project);
  headless.setStatus(1, TakeStatus::kAccepted);
  headless.autosaveNow();
  headless.flushWrites();
  auto declined = autosavePathFor(project);
  declined += ".declined";
  REQUIRE(std::filesystem::exists(declined));
  CHECK(loadProject(declined).takes[0].status == TakeStatus::kRejected);
  std::filesystem::remove_all(dir);
}

// A take may hold any finite positions (an imported file's, scaled 1e6 here): its bones are far
// outside 0.001-20 m, and the draft the project file would refuse must not get them.
TEST_CASE("take's skeleton refuses bones generation cannot use, naming the take", "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_ui_take_bones");
  Project project;
  Take giant = test::restTake("giant", 20);
  auto clip = std::make_shared<MotionClip>(*giant.motion);
  for (float& v : clip->xyz) v *= 1e6f;
  giant.motion = clip;
  project.add(giant);
  project.selected_take = 1;
  std::filesystem::create_directories(dir);
  saveProject(dir / "p.json", project);
  StudioController controller(nullptr, dir / "p.json");
  controller.open(dir / "p.json");
  HeadlessStudio studio(controller);
  studio.frames(2);
  CHECK_FALSE(studio.ui().useTakeSkeleton());
  CHECK_THAT(controller.messages().back(),
             Catch::Contains("take's skeleton: take 1") && Catch::Contains("expected"));
  studio.frames(2);
  controller.setStatus(1, TakeStatus::kAccepted);
  controller.save();
  controller.flushWrites();
  CHECK_FALSE(controller.unsaved());
  std::filesystem::remove_all(dir);
}

// Found by review: closing the window quit at once, and changes that could not be autosaved (a
// folder the studio cannot write, a full disk) were lost with only a status-bar line.
TEST_CASE("closing the window with changes that could not be autosaved asks first",
          "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_ui_quit");
  const auto project = test::writeProjectOf(dir, 1);
  StudioController controller(nullptr, project);
  controller.open(project);
  HeadlessStudio studio(controller);
  studio.frames(2);
  CHECK(studio.ui().confirmQuit());  // nothing unsaved: quits
  // A folder where the autosave would go (older than the project: not an earlier session's).
  std::filesystem::create_directories(autosavePathFor(project));
  std::filesystem::last_write_time(
      autosavePathFor(project), std::filesystem::last_write_time(project) - std::chrono::hours(1));
  controller.setStatus(1, TakeStatus::kAccepted);
  CHECK_FALSE(studio.ui().confirmQuit());
  studio.frames(2);
  CHECK(studio.ui().quitPromptOpen());
  CHECK_FALSE(studio.ui().quitConfirmed());
  // Once the changes can go somewhere, closing quits (and they are in the autosave).
  std::filesystem::remove(autosavePathFor(project));
  CHECK(studio.ui().confirmQuit());
  CHECK(loadProject(autosavePathFor(project)).takes[0].status == TakeStatus::kAccepted);
  std::filesystem::remove_all(dir);
}

TEST_CASE("Invent shows an unknown name's near matches, a known one's T-pose", "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_ui_invent");
  StudioController controller(test::openShippedModel(), dir / "p.json");
  HeadlessStudio studio(controller);
  studio.frames(2);
  studio.ui().inventName() = "tigre";
  controller.previewSpecies("tigre", 0, 0);
  controller.waitForJobs();
  studio.frame();
  CHECK_FALSE(controller.speciesPreview().has_value());
  CHECK_THAT(controller.speciesPreviewError(),
             Catch::Contains("tigre") && Catch::Contains("did you mean: tiger"));
  controller.previewSpecies("okapi", 0, 0);
  controller.waitForJobs();
  studio.frames(2);
  REQUIRE(controller.speciesPreview().has_value());
  CHECK(controller.speciesPreview()->plan == BodyPlan::kQuadruped);
  // A scale that would take a bone beyond 20 m is refused; the preview keeps its lengths.
  const BoneLengths unscaled = controller.speciesPreview()->bones;
  controller.scalePreviewBone(0, 1e6);
  CHECK(controller.speciesPreview()->bones == unscaled);
  CHECK_THAT(controller.messages().back(), Catch::Contains("Invent: not scaled"));
  // The viewport draws it: pixels in the viewport differ from its empty background.
  const RgbImage shot = studio.screenshot();
  const UiRect v = studio.ui().viewportRect();
  int figure = 0;
  const render::ViewColours colours;
  const Rgb floor{static_cast<uint8_t>(255 * colours.floor.r),
                  static_cast<uint8_t>(255 * colours.floor.g),
                  static_cast<uint8_t>(255 * colours.floor.b)};
  for (int y = static_cast<int>(v.y + v.h * 0.2f); y < v.y + v.h * 0.8f; ++y)
    for (int x = static_cast<int>(v.x + v.w * 0.2f); x < v.x + v.w * 0.8f; ++x) {
      const Rgb c = shot.at(x, y);
      figure += std::abs(c.r - c.b) > 60;  // blue or orange limbs; the floor is grey
    }
  (void)floor;
  CHECK(figure > 200);
  // A longer-leg slider stretches the legs' bones of the preview.
  const double before = controller.speciesPreview()->bones[kLeftKnee - 1];
  controller.scalePreviewBone(kLeftKnee - 1, 1.5);
  CHECK(controller.speciesPreview()->bones[kLeftKnee - 1] == Approx(1.5 * before));

  // "Use for generation" generates on the skeleton as shown, the slider's longer thigh too.
  studio.ui().useSpeciesPreview();
  GenerateRequest& request = studio.ui().request();
  CHECK(request.species == "okapi");
  REQUIRE(request.bones.has_value());
  request.prompt = "an okapi walks forward";
  request.frames = 40;
  controller.generate(request);
  controller.waitForJobs();
  REQUIRE(controller.project().takes.size() == 1);
  const BoneLengths shown = controller.speciesPreview()->bones;
  const BoneLengths got = meanBoneLengths(*controller.project().takes.back().motion);
  for (int b = 0; b < kNumBones; ++b) CHECK(got[b] == Approx(shown[b]).margin(1e-4));
  // Without the preview's bones (a species picked in the list) the CGAE's thigh comes back.
  request.bones.reset();
  controller.generate(request);
  controller.waitForJobs();
  REQUIRE(controller.project().takes.size() == 2);
  CHECK(meanBoneLengths(*controller.project().takes.back().motion)[kLeftKnee - 1] ==
        Approx(before).margin(1e-4));

  // Invent's skeleton to a bones file (`xmogen generate --bones`'s format) and back.
  const std::filesystem::path bones_file = dir / "rig" / "okapi.bones.json";
  REQUIRE(controller.savePreviewBones(bones_file));
  const SkeletonFile saved = readSkeletonFile(bones_file);
  CHECK(saved.species == "okapi");
  CHECK(saved.bones == shown);
  // With another species shown, loading the file previews the okapi again, on the file's bones.
  controller.previewSpecies("tiger", 0, 0);
  controller.waitForJobs();
  REQUIRE(controller.speciesPreview()->species == "tiger");
  CHECK(controller.loadPreviewBones(bones_file) == "okapi");
  controller.waitForJobs();
  REQUIRE(controller.speciesPreview().has_value());
  CHECK(controller.speciesPreview()->species == "okapi");
  CHECK(controller.speciesPreview()->plan == BodyPlan::kQuadruped);
  CHECK(controller.speciesPreview()->bones == shown);
  const auto rest = restPose(BodyPlan::kQuadruped, shown);
  for (int j = 0; j < kNumJoints; ++j) CHECK(controller.speciesPreview()->pose[j].y == rest[j].y);
  // A misspelt name says so and keeps the skeleton shown.
  controller.previewSpecies("okapj", 0, 0);
  controller.waitForJobs();
  CHECK_THAT(controller.speciesPreviewError(), Catch::Contains("okapj"));
  REQUIRE(controller.speciesPreview().has_value());
  CHECK(controller.speciesPreview()->bones == shown);
  // A broken file is refused naming the file and the bone; the preview stays as it was.
  BoneLengths broken = shown;
  broken[kLeftAnkle - 1] = -0.1;
  writeFileAtomically(
      dir / "broken.json",
      nlohmann::json{{"bones", std::vector<double>(broken.begin(), broken.end())}}.dump());
  CHECK(controller.loadPreviewBones(dir / "broken.json").empty());
  CHECK_THAT(controller.speciesPreviewError(),
             Catch::Contains("broken.json") && Catch::Contains("bones[6] (left_ankle) is -0.1"));
  CHECK(controller.speciesPreview()->bones == shown);

  // Reopened, the project's first take gives its skeleton back to the Prompt panel: the Invent
  // bones it was made on are not lost with the session.
  controller.saveAs(dir / "p.json");
  controller.flushWrites();
  controller.open(dir / "p.json");
  const int first = controller.project().takes.front().id;
  controller.selectTake(first);
  request.bones.reset();
  request.species = "tiger";
  REQUIRE(studio.ui().useTakeSkeleton());
  CHECK(request.species == "okapi");
  REQUIRE(request.bones.has_value());
  for (int b = 0; b < kNumBones; ++b) CHECK((*request.bones)[b] == Approx(shown[b]).margin(1e-4));
  studio.frames(2);  // the Prompt panel says whose bones they are
  controller.selectTake(0);
  CHECK_FALSE(studio.ui().useTakeSkeleton());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace xmogen::ui

namespace xmogen::ui {
namespace {

TEST_CASE("a typed prompt and Invent's tuned skeleton survive a crash and a reopened project",
          "[studio][ui]") {
  const auto dir = test::freshTempPath("studio_ui_draft");
  std::filesystem::create_directories(dir);
  const auto project = dir / "p.json";
  BoneLengths tuned{};
  {
    StudioController controller(test::openShippedModel(), project);
    HeadlessStudio studio(controller);
    studio.frames(2);
    // What the panels show at start is not an unsaved change: nothing was typed yet.
    CHECK_FALSE(controller.unsaved());
    studio.click(kPromptX, kPromptY);
    studio.type("an okapi walks forward then stops");
    studio.ui().request().seed = 41;
    studio.ui().request().quality = QualityPreset::kFinal;
    studio.frames(1);
    CHECK(controller.unsaved());
    CHECK(controller.draft().prompt == "an okapi walks forward then stops");
    CHECK(controller.draft().seed == 41);
    controller.previewSpecies("okapi", 3, 0.7);  // a rerolled individual
    controller.waitForJobs();
    controller.scalePreviewBone(kNeck - 1, 1.6);
    tuned = controller.speciesPreview()->bones;
    studio.ui().useSpeciesPreview();
    studio.frames(1);
    REQUIRE(controller.draft().preview_bones.has_value());
    CHECK(*controller.draft().preview_bones == tuned);
    CHECK(controller.draft().bones == std::optional<BoneLengths>(tuned));
    CHECK(controller.draft().bones_source == "Invent's bones");
    // The minute's autosave; then the studio dies without saving (no take was ever made).
    controller.autosaveNow();
    controller.flushWrites();
    REQUIRE(std::filesystem::exists(autosavePathFor(project)));
  }
  {
    StudioController controller(test::openShippedModel(), project);
    HeadlessStudio studio(controller);
    studio.frames(2);
    REQUIRE(studio.ui().recoveryOffer().has_value());
    // Clicked, as a user would: the recovery lands in the middle of a frame, whose end must not
    // report the fields of before it over the draft just recovered.
    const UiRect button = studio.ui().recoverButtonRect();
    REQUIRE(button.w > 0);
    studio.click(button.x + button.w / 2, button.y + button.h / 2);
    studio.frames(2);
    REQUIRE_FALSE(studio.ui().recoveryOffer().has_value());
    controller.waitForJobs();  // Invent's preview is shown again, in the background
    studio.frames(1);
    const GenerateRequest& r = studio.ui().request();
    CHECK(r.prompt == "an okapi walks forward then stops");
    CHECK(r.seed == 41);
    CHECK(r.quality == QualityPreset::kFinal);
    CHECK(r.species == "okapi");
    CHECK(r.bones == std::optional<BoneLengths>(tuned));
    CHECK(studio.ui().inventName() == "okapi");
    REQUIRE(controller.speciesPreview().has_value());
    CHECK(controller.speciesPreview()->bones == tuned);
    CHECK(controller.speciesPreview()->plan == BodyPlan::kQuadruped);
    CHECK(controller.unsaved());  // recovered, not saved yet
    // Saved, the project file holds the draft, and the window is clean.
    controller.save();
    controller.flushWrites();
    CHECK_FALSE(controller.unsaved());
    CHECK_FALSE(std::filesystem::exists(autosavePathFor(project)));
    REQUIRE(loadProject(project).draft.has_value());
    CHECK(loadProject(project).draft->prompt == "an okapi walks forward then stops");
  }
  {
    // Opened again: the fields and the preview as saved, and nothing unsaved.
    StudioController controller(test::openShippedModel(), dir / "other.json");
    HeadlessStudio studio(controller);
    studio.frames(2);
    studio.ui().request().prompt = "typed before opening";
    studio.frames(1);
    controller.open(project);
    studio.frames(1);
    controller.waitForJobs();
    studio.frames(1);
    CHECK(studio.ui().request().prompt == "an okapi walks forward then stops");
    CHECK(studio.ui().request().bones == std::optional<BoneLengths>(tuned));
    REQUIRE(controller.speciesPreview().has_value());
    CHECK(controller.speciesPreview()->bones == tuned);
    CHECK_FALSE(controller.unsaved());
    // A change to the fields alone is an unsaved change, autosaved like any other.
    studio.ui().request().prompt = "an okapi trots";
    studio.frames(1);
    CHECK(controller.unsaved());
    controller.autosaveNow();
    controller.flushWrites();
    CHECK(loadProject(autosavePathFor(project)).draft->prompt == "an okapi trots");
  }
  {
    // A file written before drafts existed: it opens with the fields as they are, clean.
    Project old = loadProject(project);
    old.draft.reset();
    saveProject(dir / "old.json", old);
    StudioController controller(nullptr, dir / "unused.json");
    HeadlessStudio studio(controller);
    studio.frames(1);
    studio.ui().request().prompt = "kept";
    studio.frames(1);
    controller.open(dir / "old.json");
    studio.frames(2);
    CHECK(studio.ui().request().prompt == "kept");
    CHECK_FALSE(controller.unsaved());
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace xmogen::ui
