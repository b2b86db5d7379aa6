#include "app/studio/studio_bench.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <thread>

#include "app/studio/frame_stats.h"
#include "app/studio/offscreen_host.h"
#include "app/studio/studio_messages.h"
#include "core/median.h"

namespace xmogen::studio {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kWarmupFrames = 30;
constexpr int kIdleFrames = 120;
constexpr int kMinGenerationFrames = 120;  // timed frames from each submit on
constexpr int kMeasuredGenerations = 20;
constexpr double kBudgetMs = 20;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Frames start at 60 Hz, as the window's do (vsync): a frame that ends early waits for the next
// tick, one that ends late starts the next at once. Back-to-back frames would take CPU from the
// job that a real window leaves to it.
class FramePacer {
 public:
  void waitForTick() {
    const auto now = Clock::now();
    if (now < next_) std::this_thread::sleep_until(next_);
    next_ = std::max(now, next_) + kPeriod;
  }

 private:
  static constexpr std::chrono::microseconds kPeriod{16667};
  Clock::time_point next_ = Clock::now();
};

double timedFrame(OffscreenHost& host) {
  static FramePacer pacer;
  pacer.waitForTick();
  const auto t0 = Clock::now();
  host.frame();
  return msSince(t0);
}

void printStats(const char* what, const FrameTimeStats& s) {
  std::printf("  %-28s %5d frames   p50 %6.2f   p90 %6.2f   p99 %6.2f   max %6.2f ms\n", what,
              s.frames, s.p50_ms, s.p90_ms, s.p99_ms, s.max_ms);
}

// The bench's project lives in a temp folder: its autosave must not land beside the user's.
struct ScratchDir {
  fs::path path = fs::temp_directory_path() /
                  ("xmogen_studio_bench_" + std::to_string(static_cast<long>(::getpid())));
  ScratchDir() { fs::create_directories(path); }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// What one timed generation gives: frame times, and how long the landed take's picture took.
struct GenerationFrames {
  std::vector<double> all;         // every frame from the submit on (at least kMinGenerationFrames)
  std::vector<double> running;     // those that began while the job ran or its result was pending
  std::vector<int> running_index;  // each running frame's number from the submit (1 = first)
  int landing_frame = 0;           // the number of the frame that applied the result
  double generation_ms = 0;        // submit to the take on the timeline
  int frames_to_picture = -1;      // frames from the take landing to its picture complete
};

// Generates `r` while rendering, timing each frame when `timed` is given. A frame counts as
// "running" when it began with the job queued or running, or before the take landed: the frame
// that applies the result (adds the take, autosaves, starts its picture) is one of them. False,
// with the reason on stderr, when the generation fails.
bool generate(OffscreenHost& host, const ui::GenerateRequest& r, GenerationFrames* timed) {
  ui::StudioController& controller = host.ui().controller();
  MessageCursor messages;
  messages.next(controller);
  const size_t takes_before = controller.project().takes.size();
  const auto submitted = Clock::now();
  controller.generate(r);
  bool done = false;
  int frames = 0, landed_at = 0;
  uint64_t redraws_at_landing = 0;
  while (!done || (timed && (frames < kMinGenerationFrames || timed->frames_to_picture < 0))) {
    const bool busy = controller.busy();
    const double ms = timedFrame(host);
    ++frames;
    if (timed) {
      timed->all.push_back(ms);
      if (busy || !done) {
        timed->running.push_back(ms);
        timed->running_index.push_back(frames);
      }
    }
    if (done && timed && timed->frames_to_picture < 0 &&
        host.ui().viewRedraws() > redraws_at_landing)
      timed->frames_to_picture = frames - landed_at;
    if (!done && controller.project().takes.size() > takes_before) {
      done = true;
      landed_at = frames;
      redraws_at_landing = host.ui().viewRedraws();
      if (timed) {
        timed->generation_ms = msSince(submitted);
        timed->landing_frame = frames;
      }
    }
    if (!done && !busy && !controller.busy()) {
      // The job ended before this frame and its result brought no take: it failed.
      std::string why = "the generation made no take";
      for (const StudioMessage& m : messages.next(controller))
        if (m.error) why = m.text;
      std::cerr << "xmogen-studio: --bench: " << why << "\n";
      return false;
    }
  }
  return true;
}

}  // namespace

int runStudioBench(const StudioOptions& o) {
  std::unique_ptr<ui::MotionService> service;
  try {
    service = ui::MotionService::open(o.model, o.threads);
  } catch (const std::exception& e) {
    std::cerr << "xmogen-studio: --bench needs a model: " << e.what() << "\n";
    return 1;
  }
  const int final_iterations = service->iterations(ui::QualityPreset::kFinal);
  ScratchDir scratch;
  ui::StudioController controller(std::move(service), scratch.path / "bench.xmogen.json");
  OffscreenHost host(controller, o.width, o.height);

  std::printf("xmogen-studio bench: %dx%d headless (%s), model %s, %d LibTorch thread(s)\n",
              o.width, o.height, host.glRenderer().c_str(), o.model.string().c_str(), o.threads);
  ui::GenerateRequest& r = host.ui().request();
  r.prompt = "a person walks forward then turns left";
  r.species = "human_adult_man";
  r.frames = 80;
  r.quality = ui::QualityPreset::kFinal;
  r.variants = 1;

  // Warm-up: frames, and a first generation (LibTorch's first call, the figure's scene), so the
  // idle frames below show a take as the ones during the measured generation do.
  for (int i = 0; i < kWarmupFrames; ++i) host.frame();
  r.seed = 1;
  if (!generate(host, r, nullptr)) return 1;
  std::vector<double> idle;
  for (int i = 0; i < kIdleFrames; ++i) idle.push_back(timedFrame(host));

  // The measured generations: a person and a tiger in turn (more bones, ghosts and shadows).
  std::vector<double> all, running, person_ms, tiger_ms, picture_frames;
  // Where the tail comes from: every running frame with the generation it belongs to, its number
  // from the submit and how many frames the job took until it landed.
  struct RunningFrame {
    double ms;
    int generation, index, landing;
  };
  std::vector<RunningFrame> running_frames;
  for (int g = 0; g < kMeasuredGenerations; ++g) {
    const bool tiger = g % 2 == 1;
    r.prompt =
        tiger ? "a tiger walks forward then turns left" : "a person walks forward then turns left";
    r.species = tiger ? "tiger" : "human_adult_man";
    r.seed = 2 + g;
    GenerationFrames timed;
    if (!generate(host, r, &timed)) return 1;
    all.insert(all.end(), timed.all.begin(), timed.all.end());
    running.insert(running.end(), timed.running.begin(), timed.running.end());
    for (size_t i = 0; i < timed.running.size(); ++i)
      running_frames.push_back(
          {timed.running[i], g + 1, timed.running_index[i], timed.landing_frame});
    (tiger ? tiger_ms : person_ms).push_back(timed.generation_ms);
    picture_frames.push_back(timed.frames_to_picture);
  }
  const FrameTimeStats idle_stats = frameTimeStats(idle);
  const FrameTimeStats run_stats = frameTimeStats(running);
  const FrameTimeStats all_stats = frameTimeStats(all);
  std::printf(
      "%d generations (person and tiger in turn, walks forward then turns left), %d frames, final "
      "quality (%d iterations): median %.2f s wall for the person, %.2f s for the tiger (submit "
      "to take on the timeline)\n",
      kMeasuredGenerations, r.frames, final_iterations, median(person_ms) / 1000,
      median(tiger_ms) / 1000);
  std::printf(
      "frame times (one studio frame, drawn to the end: glFinish; frames start at 60 Hz):\n");
  printStats("idle (a take shown)", idle_stats);
  printStats("while a job ran / landed", run_stats);
  printStats("from each submit (>= 120)", all_stats);
  std::sort(running_frames.begin(), running_frames.end(),
            [](const RunningFrame& a, const RunningFrame& b) { return a.ms > b.ms; });
  std::printf("  slowest while a job ran:");
  for (size_t i = 0; i < std::min<size_t>(3, running_frames.size()); ++i) {
    const RunningFrame& f = running_frames[i];
    std::printf("%s %.1f ms (generation %d, frame %d of %d%s)", i ? ";" : "", f.ms, f.generation,
                f.index, f.landing, f.index == f.landing ? ", the landing frame" : "");
  }
  std::printf("\n");
  // The price of spreading a new picture over frames: how long the old one stands in.
  std::printf("frames from a take landing to its picture drawn: median %.0f, max %.0f\n",
              median(picture_frames),
              *std::max_element(picture_frames.begin(), picture_frames.end()));
  // "During generation": the frames rendered while the job ran (all of them if it was quicker
  // than a frame).
  const FrameTimeStats& during = run_stats.frames > 0 ? run_stats : all_stats;
  if (idle_stats.p99_ms > 0 && idle_stats.p50_ms > 0)
    std::printf("generating / idle: p50 %.2fx, p99 %.2fx\n", during.p50_ms / idle_stats.p50_ms,
                during.p99_ms / idle_stats.p99_ms);
  std::printf("p99 during generation under %.0f ms: %s (%.2f ms)\n", kBudgetMs,
              during.p99_ms < kBudgetMs ? "yes" : "no", during.p99_ms);
  return 0;
}

}  // namespace xmogen::studio
