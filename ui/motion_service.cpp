#include "ui/motion_service.h"

#include <algorithm>
#include <stdexcept>

#include "core/species_table.h"
#include "models/compute_threads.h"
#include "models/xmogen_model.h"

namespace xmogen::ui {

namespace {

class ModelService final : public MotionService {
 public:
  explicit ModelService(std::shared_ptr<XMoGenModel> model) : model_(std::move(model)) {}

  int minFrames() const override { return model_->minFrames(); }
  int maxFrames() const override { return model_->maxFrames(); }
  int iterations(QualityPreset quality) const override {
    return settings(quality).sampler.iterations;
  }
  double defaultGuidance() const override { return model_->defaultSettings().sampler.guidance; }

  std::vector<ServiceMotion> generate(const GenerateRequest& request, const ProgressFn& progress,
                                      const std::atomic<bool>* cancel,
                                      const PreviewFn& preview) override {
    std::vector<MotionRequest> requests;
    for (int k = 0; k < std::max(1, request.variants); ++k) {
      MotionRequest r;
      r.prompt = request.prompt;
      r.species = request.species;
      r.frames = request.frames;
      r.seed = request.seed + static_cast<uint64_t>(k);
      r.bones = request.bones;
      requests.push_back(r);
    }
    GenerationSettings s = settings(request.quality);
    s.sampler.guidance = request.guidance;  // the Prompt panel's; edits keep the bundle's
    const std::vector<GeneratedMotion> motions = model_->generate(
        requests, s,
        [&](int i, int n) {
          if (progress) progress(i, n);
        },
        cancel, preview ? GenerationPreview(preview) : GenerationPreview());
    std::vector<ServiceMotion> out;
    for (size_t k = 0; k < motions.size(); ++k)
      out.push_back(toService(motions[k], requests[k].seed));
    return out;
  }

  ServiceMotion regenerate(const MotionClip& clip, const std::string& species,
                           const FrameSpan& mask, const std::string& prompt, uint64_t seed,
                           QualityPreset quality) override {
    // The model's ranges are inclusive (core/clip_edit.h); the studio's end is exclusive.
    const FrameRange frames{mask.begin, mask.end - 1};
    return toService(model_->edit(clip, species, frames, prompt, seed, settings(quality)), seed);
  }

  ServiceMotion transition(const MotionClip& a, const std::string& species_a, const MotionClip& b,
                           const std::string& species_b, int bridge_frames,
                           const std::string& prompt, uint64_t seed,
                           QualityPreset quality) override {
    return toService(model_->transition(a, species_a, b, species_b, bridge_frames, prompt, seed,
                                        settings(quality)),
                     seed);
  }

  SkeletonPreview skeleton(const std::string& species, uint64_t seed, double temperature) override {
    const GeneratedMotion m = model_->skeletonFor(species, seed, temperature);
    SkeletonPreview p;
    p.species = m.species;
    p.resolved_as = m.resolved_as;
    p.plan = m.plan;
    p.bones = m.bones;
    p.pose = restPose(m.plan, m.bones);
    return p;
  }

 private:
  // Final: the bundle's own sampler settings (its guidance included). Draft: half the
  // iterations and ODE steps (at least 4 and 2), about 4x faster, for trying prompts.
  GenerationSettings settings(QualityPreset quality) const {
    GenerationSettings s = model_->defaultSettings();
    if (quality == QualityPreset::kDraft) {
      s.sampler.iterations = std::max(4, s.sampler.iterations / 2);
      s.sampler.ode_steps = std::max(2, s.sampler.ode_steps / 2);
    }
    return s;
  }

  static ServiceMotion toService(const GeneratedMotion& m, uint64_t seed) {
    ServiceMotion s;
    s.species = m.species;
    s.resolved_as = m.resolved_as;
    s.plan = m.plan;
    s.clip = m.clip;
    s.seed = seed;
    s.cancelled = m.cancelled;
    return s;
  }

  std::shared_ptr<XMoGenModel> model_;
};

}  // namespace

std::unique_ptr<MotionService> MotionService::open(const std::filesystem::path& bundle,
                                                   int threads) {
  setComputeThreads(std::max(1, threads));
  return std::make_unique<ModelService>(XMoGenModel::open(bundle));
}

}  // namespace xmogen::ui
