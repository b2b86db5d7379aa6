// What the studio asks of the trained model, with no LibTorch in the header (the UI's files
// compile without it): generate, regenerate a masked range, bridge two takes, the CGAE's T-pose
// for any animal name. Implemented over models/xmogen_model.h. Calls block: the studio makes
// them on its job thread (ui/job_runner.h), never on the UI thread.
#pragma once

#include <array>
#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/motion_clip.h"
#include "core/skeleton.h"
#include "core/timeline_view.h"

namespace xmogen::ui {

enum class QualityPreset { kDraft, kFinal };  // fewer / more sampler iterations

struct GenerateRequest {
  std::string prompt;
  std::string species = "human_adult_man";
  int frames = 80;  // 0: the model's length estimator
  uint64_t seed = 1;
  double guidance = 3.0;  // the studio starts it at the bundle's own (defaultGuidance)
  QualityPreset quality = QualityPreset::kDraft;
  int variants = 1;  // seeds seed, seed+1, ...
  // The skeleton to generate on: Invent's preview as the user left it (its individual, its
  // bone sliders). Unset: the species' typical member from the CGAE.
  std::optional<BoneLengths> bones = std::nullopt;
};

struct ServiceMotion {
  std::string species;      // as asked
  std::string resolved_as;  // table id or WordNet name
  BodyPlan plan = BodyPlan::kBiped;
  MotionClip clip;
  uint64_t seed = 0;
  bool cancelled = false;
};

struct SkeletonPreview {
  std::string species, resolved_as;
  BodyPlan plan = BodyPlan::kBiped;
  BoneLengths bones{};
  std::array<Vec3, kNumJoints> pose{};  // rest pose with those bones
};

using ProgressFn = std::function<void(int done, int total)>;
// The first variant's motion after each sampler iteration, tokens still masked as a neutral pose
// (models/xmogen_model.h GenerationPreview): the Prompt panel's live preview.
using PreviewFn = std::function<void(int done, int total, const MotionClip& partial)>;

class MotionService {
 public:
  // Opens a model bundle; throws std::runtime_error naming the folder when it cannot.
  // threads: LibTorch intra-op threads (leave one core to the UI).
  static std::unique_ptr<MotionService> open(const std::filesystem::path& bundle, int threads);
  virtual ~MotionService() = default;

  virtual int minFrames() const = 0;
  virtual int maxFrames() const = 0;
  virtual int iterations(QualityPreset quality) const = 0;
  // The guidance weight the bundle's config ships with (chosen on the validation clips): the
  // Prompt panel's starting value, and what regenerate and transition use.
  virtual double defaultGuidance() const = 0;

  virtual std::vector<ServiceMotion> generate(const GenerateRequest& request,
                                              const ProgressFn& progress,
                                              const std::atomic<bool>* cancel,
                                              const PreviewFn& preview = {}) = 0;
  // The frames [mask.begin, mask.end) regenerated from `prompt`; outside them the clip is kept
  // bit for bit.
  virtual ServiceMotion regenerate(const MotionClip& clip, const std::string& species,
                                   const FrameSpan& mask, const std::string& prompt, uint64_t seed,
                                   QualityPreset quality) = 0;
  virtual ServiceMotion transition(const MotionClip& a, const std::string& species_a,
                                   const MotionClip& b, const std::string& species_b,
                                   int bridge_frames, const std::string& prompt, uint64_t seed,
                                   QualityPreset quality) = 0;
  // The CGAE's T-pose (typical member at temperature 0, an individual above). Throws
  // core's UnknownSpeciesName (with near matches) for a name neither the table nor WordNet knows as
  // an animal.
  virtual SkeletonPreview skeleton(const std::string& species, uint64_t seed,
                                   double temperature) = 0;
};

}  // namespace xmogen::ui
