// The trained X-MoGen model as one object, opened from a bundle (models/bundle.h): what the CLI's
// generate/edit/transition/tpose verbs and the studio call. It owns the frozen text tower, the
// CGAE, the motion AE (as a MotionCodec), the stage-2 generator and the length estimator, and
// turns requests into clips of joint positions:
//
//   species name -> resolveSpecies (table row or any WordNet animal) -> c -> CGAE typical member
//   (or a sampled individual) -> bone lengths -> T-pose token
//   prompt -> text tower -> s, W            frames (or the length estimator) -> L = frames/4 tokens
//   Sampler -> L latent tokens -> AE decoder -> features -> positions with the species' bones
//   -> optional foot-contact cleanup (core/foot_cleanup.h)
//
// Edits and transitions go through the same Sampler with the tokens that are kept marked known,
// then core/clip_edit.h puts the kept frames back bit-identical (DESIGN §4 Inference).
//
// Threading: one generation at a time per object (the modules are shared); LibTorch uses its
// intra-op threads inside a call.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/clip_edit.h"
#include "core/foot_cleanup.h"
#include "core/motion_clip.h"
#include "core/motion_features.h"
#include "core/skeleton.h"
#include "models/model_config.h"
#include "models/sampler.h"

namespace xmogen {

struct MotionRequest {
  std::string prompt;             // checked with core/prompt_check.h
  std::string species = "human";  // table id or any animal/person name WordNet knows
  int frames = 0;                 // 0: predicted by the length estimator
  uint64_t seed = 0;              // noise, unmasking order and (if sampled) the individual
  // 0: the species' typical member; > 0: z ~ N(0, t^2 I), at most kMaxIndividualTemperature
  // (the CGAE's latent is a unit Gaussian: ten of its sigmas are no individual of any species,
  // and 1e5 decoded to NaN bones).
  double individual_temperature = 0;
  static constexpr double kMaxIndividualTemperature = 10;
  // The skeleton to generate on (metres, core/bones_file.h), instead of the CGAE's prediction for
  // the species: an animator's own rig, or the species' measured bones. The species still gives
  // the body plan. Unset: the CGAE's member above. Not together with individual_temperature > 0.
  std::optional<BoneLengths> bones = std::nullopt;
};

struct GenerationSettings {
  // Iterations, ODE steps, solver, guidance, temperature. Its seed is ignored: every request
  // carries its own.
  SamplerOptions sampler;
  bool foot_cleanup = true;
  FootCleanupOptions cleanup;
};

struct GeneratedMotion {
  std::string species;      // the name asked for
  std::string resolved_as;  // table id, or the WordNet name used
  BodyPlan plan = BodyPlan::kBiped;
  BoneLengths bones{};  // the skeleton the motion was generated for
  MotionClip clip;
  FootCleanupReport cleanup;
  bool cancelled = false;
};

// After each sampler iteration of a generate() call: 1-based iteration of `iterations`.
using GenerationProgress = std::function<void(int iteration, int iterations)>;
// After each sampler iteration: the first request's motion decoded from the tokens filled in so
// far (tokens still masked decode as zero latents, a neutral pose), for the studio's live
// preview of the iterations. Costs one AE decode per iteration.
using GenerationPreview =
    std::function<void(int iteration, int iterations, const MotionClip& partial)>;

class MotionCodec;

// What generate() makes of one sample's raw (L, d) latents: the clip they decode to on the
// skeleton `bones` from `start`, its first `frames` frames (all of them when frames < 0), then
// the foot cleanup when `settings` ask for it (its report into `report`). The evaluation's
// "decoded as generated" row uses it too, so that row stays what generation does.
MotionClip decodeAsGenerated(MotionCodec& codec, const torch::Tensor& latents,
                             const BoneLengths& bones, BodyPlan plan,
                             const GenerationSettings& settings, int frames = -1,
                             const RootStart& start = {}, FootCleanupReport* report = nullptr);

class XMoGenModel {
 public:
  // Opens and checks the bundle (hashes, shapes; every part the model needs: textenc, cgae, ae,
  // gen, length). Throws std::runtime_error naming the folder and what is missing or wrong.
  // `expected_config`, when not empty, must be the bundle's config name.
  static std::shared_ptr<XMoGenModel> open(const std::filesystem::path& bundle_dir,
                                           const std::string& expected_config = "");
  ~XMoGenModel();

  const ModelConfig& config() const;
  const std::filesystem::path& bundleDir() const;
  // Frames a generation may ask for (the train split's range, multiples of 4).
  int minFrames() const;
  int maxFrames() const;
  // Settings from the bundle config's sample section, cleanup on.
  GenerationSettings defaultSettings() const;

  // Resolved species, its plan and bone lengths for a request (throws UnknownSpeciesName with
  // suggestions for an unknown name).
  GeneratedMotion skeletonFor(const std::string& species, uint64_t seed = 0,
                              double individual_temperature = 0) const;

  // One batched generation. Throws std::invalid_argument for a bad prompt or frames outside
  // [minFrames, maxFrames] (naming the request) before any work is done.
  std::vector<GeneratedMotion> generate(const std::vector<MotionRequest>& requests,
                                        const GenerationSettings& settings,
                                        const GenerationProgress& progress = {},
                                        const std::atomic<bool>* cancel = nullptr,
                                        const GenerationPreview& preview = {}) const;

  // Regenerates the frames of `mask` of a clip performed by `species` (its own bone lengths are
  // kept) from `prompt`; frames outside the mask are the clip's, bit for bit.
  GeneratedMotion edit(const MotionClip& clip, const std::string& species, const FrameRange& mask,
                       const std::string& prompt, uint64_t seed,
                       const GenerationSettings& settings) const;

  // Clip `a` (species_a), then a generated bridge, then clip `b` (species_b, turned and moved to
  // continue where the bridge ends). Bone lengths ease from a's to b's over the bridge. An empty
  // prompt generates the bridge unconditionally. Token granularity: the bridge is bridge_frames
  // rounded up to a multiple of 4; a's last (a.frames - 1) % 4 frames and b's frame 0 (the root
  // start of its encoding) are not part of the result.
  GeneratedMotion transition(const MotionClip& a, const std::string& species_a, const MotionClip& b,
                             const std::string& species_b, int bridge_frames,
                             const std::string& prompt, uint64_t seed,
                             const GenerationSettings& settings) const;

 private:
  XMoGenModel();
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace xmogen
