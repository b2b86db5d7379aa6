#include "models/xmogen_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/bones_file.h"
#include "core/prompt_check.h"
#include "core/rng.h"
#include "core/species_table.h"
#include "models/bundle.h"
#include "models/bundle_parts.h"
#include "models/cgae.h"
#include "models/edit_requests.h"
#include "models/generator.h"
#include "models/length_estimator.h"
#include "models/motion_codec.h"
#include "models/text_encoder.h"
#include "models/tokenizer.h"
#include "models/vocabulary.h"

namespace xmogen {

struct XMoGenModel::State {
  std::filesystem::path dir;
  ModelConfig config;
  SpeciesTable table;
  std::unique_ptr<TransformerTextTower> tower;
  Cgae cgae{nullptr};
  std::unique_ptr<MotionCodec> codec;
  XMoGenGenerator generator{nullptr};
  LengthEstimator length{nullptr};
  LengthRange range;
};

namespace {

// The foot cleanup for frames pasted between frames the user already has (an edit's mask, a
// transition's bridge): not grounded, since one vertical shift of the whole clip would open a
// step at the paste's edges.
FootCleanupOptions inPlaceCleanup(FootCleanupOptions options) {
  options.ground = false;
  return options;
}

// Which `xmogen train` stage writes each part the model needs.
const std::vector<std::pair<std::string, std::string>> kParts{
    {"textenc", "textenc"}, {"cgae", "cgae"}, {"ae", "ae"}, {"gen", "gen"}, {"length", "gen"}};

BoneLengths clipBones(const MotionClip& clip) {
  const auto f = clip.frame(0);
  return boneLengthsOf(f.data());
}

// Frames of a request as token counts: the decoder gives 4 frames per token; a length that is
// not a multiple of 4 is decoded from one more token and cut.
int64_t tokensFor(int frames) { return (frames + kFramesPerToken - 1) / kFramesPerToken; }

std::string requestName(size_t i, size_t n) {
  return n == 1 ? std::string("request") : "request " + std::to_string(i + 1);
}

// The last check before a motion leaves the model: settings inside their ranges can still meet
// weights that overflow (a bundle trained on other data, an extreme skeleton), and a clip with
// NaN must never reach an exporter, which would write "nan" into a file exit 0.
void requireFinite(const MotionClip& clip, const std::string& who) {
  for (size_t i = 0; i < clip.xyz.size(); ++i)
    if (!std::isfinite(clip.xyz[i]))
      throw std::runtime_error(who + ": the generated motion has a non-finite joint position " +
                               "(frame " + std::to_string(i / (kNumJoints * 3)) +
                               "): try a lower guidance or temperature, or another skeleton");
}

}  // namespace

MotionClip decodeAsGenerated(MotionCodec& codec, const torch::Tensor& latents,
                             const BoneLengths& bones, BodyPlan plan,
                             const GenerationSettings& settings, int frames, const RootStart& start,
                             FootCleanupReport* report) {
  MotionClip clip = codec.decodeTokens(latents, bones, start);
  if (frames >= 0) clip = clipFrames(clip, {0, frames - 1});
  if (settings.foot_cleanup) clip = cleanFootContacts(clip, plan, settings.cleanup, report);
  return clip;
}

XMoGenModel::XMoGenModel() : state_(std::make_unique<State>()) {}
XMoGenModel::~XMoGenModel() = default;

std::shared_ptr<XMoGenModel> XMoGenModel::open(const std::filesystem::path& dir,
                                               const std::string& expected_config) {
  if (std::filesystem::exists(dir) && !std::filesystem::is_directory(dir))
    throw std::runtime_error("model bundle " + dir.string() +
                             " is a file; a bundle is the folder that holds manifest.json");
  if (!std::filesystem::is_directory(dir))
    throw std::runtime_error("model bundle " + dir.string() +
                             " does not exist (train one with `xmogen train all` or pass --model)");
  const Bundle bundle = Bundle::open(dir);
  if (!expected_config.empty() && bundle.configName() != expected_config)
    throw std::runtime_error(dir.string() + ": the bundle was trained with config '" +
                             bundle.configName() + "', not '" + expected_config + "'");
  for (const auto& [part, stage] : kParts)
    if (!bundle.hasPart(part))
      throw std::runtime_error(dir.string() + ": the bundle has no '" + part +
                               "' part (run `xmogen train " + stage + "`)");
  std::shared_ptr<XMoGenModel> model(new XMoGenModel());
  State& s = *model->state_;
  s.dir = dir;
  s.config = bundleConfig(bundle);
  s.table = bundleSpecies(bundle);

  const Vocabulary vocabulary = Vocabulary::fromJson(bundle.vocabulary().dump());
  TextEncoder encoder(s.config.text, vocabulary.size());
  bundle.loadInto("textenc", *encoder);
  freezeModule(*encoder);
  s.tower = std::make_unique<TransformerTextTower>(Tokenizer(vocabulary, s.config.text.max_words),
                                                   encoder);

  s.cgae = loadCgaePart(bundle, s.config.cgae);

  MotionAe ae(s.config.ae, bundle.stats());
  bundle.loadInto("ae", *ae);
  s.codec = std::make_unique<MotionCodec>(ae, bundle.stats());

  s.generator = XMoGenGenerator(s.config, s.tower->width());
  bundle.loadInto("gen", *s.generator);
  s.generator->eval();

  s.length = loadLengthPart(bundle, s.tower->width());
  s.range = s.length->range();
  return model;
}

const ModelConfig& XMoGenModel::config() const { return state_->config; }
const std::filesystem::path& XMoGenModel::bundleDir() const { return state_->dir; }
int XMoGenModel::minFrames() const { return state_->range.minFrames(); }
int XMoGenModel::maxFrames() const {
  // The generator saw sequences of at most gen_max_frames (longer clips were windowed), the
  // length estimator the train split's range: the smaller bound is what the model was trained on.
  return std::min(state_->range.maxFrames(),
                  state_->config.train.gen_max_frames / kFramesPerToken * kFramesPerToken);
}

GenerationSettings XMoGenModel::defaultSettings() const {
  GenerationSettings settings;
  settings.sampler = SamplerOptions::fromConfig(state_->config.sample);
  return settings;
}

GeneratedMotion XMoGenModel::skeletonFor(const std::string& species, uint64_t seed,
                                         double temperature) const {
  const ResolvedSpecies resolved = resolveSpecies(species, state_->table);
  std::vector<float> z(static_cast<size_t>(state_->cgae->latentDim()), 0.0f);
  if (temperature > 0) {
    // Its own stream: the individual does not change when the sampler's use of the seed does.
    Rng rng = Rng::forStream(seed, 0x7105e);
    for (float& v : z) v = static_cast<float>(temperature * rng.normal());
  }
  GeneratedMotion out;
  out.species = species;
  out.resolved_as = resolved.table_entry ? resolved.table_entry->id : resolved.name;
  out.plan = resolved.plan;
  out.bones = state_->cgae->sampleBones(resolved.condition, z, resolved.cues);
  return out;
}

std::vector<GeneratedMotion> XMoGenModel::generate(const std::vector<MotionRequest>& requests,
                                                   const GenerationSettings& settings,
                                                   const GenerationProgress& progress,
                                                   const std::atomic<bool>* cancel,
                                                   const GenerationPreview& preview) const {
  State& s = *state_;
  if (requests.empty()) throw std::invalid_argument("generate: no requests");
  settings.sampler.validate();
  // Everything a request can get wrong is checked before any work.
  std::vector<std::string> prompts;
  std::vector<GeneratedMotion> out;
  for (size_t i = 0; i < requests.size(); ++i) {
    const MotionRequest& r = requests[i];
    const std::string who = requestName(i, requests.size());
    try {
      prompts.push_back(checkPrompt(r.prompt));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(who + ": prompt: " + e.what());
    }
    if (r.frames != 0 && (r.frames < minFrames() || r.frames > maxFrames()))
      throw std::invalid_argument(who + ": frames " + std::to_string(r.frames) +
                                  " is outside the range this model was trained on [" +
                                  std::to_string(minFrames()) + ", " + std::to_string(maxFrames()) +
                                  "]");
    if (!(r.individual_temperature >= 0 &&
          r.individual_temperature <= MotionRequest::kMaxIndividualTemperature))
      throw std::invalid_argument(
          who + ": individual_temperature must be in [0, " +
          std::to_string(static_cast<int>(MotionRequest::kMaxIndividualTemperature)) + "]");
    if (r.bones && r.individual_temperature > 0)
      throw std::invalid_argument(who +
                                  ": bones and individual_temperature > 0 both choose the "
                                  "skeleton; expected one of them");
    if (r.bones) {
      const std::string problem = skeletonBonesProblem(*r.bones);
      if (!problem.empty()) throw std::invalid_argument(who + ": bones: " + problem);
    }
    out.push_back(skeletonFor(r.species, r.seed, r.individual_temperature));
    if (r.bones) out.back().bones = *r.bones;
  }
  const TextFeatures text = s.tower->encode(prompts);

  std::vector<int> frames(requests.size());
  std::vector<int> predicted;
  bool any_predicted = false;
  for (const MotionRequest& r : requests) any_predicted |= r.frames == 0;
  if (any_predicted) predicted = s.length->predictFrames(text.sentence);
  SampleRequests batch;
  std::vector<BoneLengths> bones;
  std::vector<BodyPlan> plans;
  for (size_t i = 0; i < requests.size(); ++i) {
    frames[i] = requests[i].frames != 0 ? requests[i].frames : predicted[i];
    batch.tokens.push_back(tokensFor(frames[i]));
    batch.seeds.push_back(requests[i].seed);
    bones.push_back(out[i].bones);
    plans.push_back(out[i].plan);
  }
  batch.tpose = tposeTensor(bones, plans);
  batch.text = text;

  Sampler sampler(s.generator, settings.sampler);
  const SampleResult result = sampler.sample(
      batch,
      [&](const SampleProgress& p) {
        if (progress) progress(p.iteration, p.iterations);
        if (preview) {
          const int64_t n = batch.tokens[0];
          const torch::Tensor filled = ~p.masked[0].slice(0, 0, n);
          const torch::Tensor latents =
              s.generator->denormalizeLatents(p.tokens[0].slice(0, 0, n)) *
              filled.unsqueeze(-1).to(torch::kFloat);
          const MotionClip decoded = s.codec->decodeTokens(latents, out[0].bones);
          preview(p.iteration, p.iterations, clipFrames(decoded, {0, frames[0] - 1}));
        }
      },
      cancel);
  for (size_t i = 0; i < requests.size(); ++i) {
    GeneratedMotion& g = out[i];
    g.cancelled = result.cancelled;
    if (result.cancelled) continue;
    const torch::Tensor latents =
        result.latents[static_cast<int64_t>(i)].slice(0, 0, batch.tokens[i]);
    g.clip =
        decodeAsGenerated(*s.codec, latents, g.bones, g.plan, settings, frames[i], {}, &g.cleanup);
    requireFinite(g.clip, requestName(i, requests.size()));
  }
  return out;
}

GeneratedMotion XMoGenModel::edit(const MotionClip& clip, const std::string& species,
                                  const FrameRange& mask, const std::string& prompt, uint64_t seed,
                                  const GenerationSettings& settings) const {
  State& s = *state_;
  settings.sampler.validate();
  const std::string text_prompt = checkPrompt(prompt);
  const int64_t tokens = MotionCodec::tokensForFrames(clip.frames);
  if (tokens < 1)
    throw std::invalid_argument("edit: the clip has " + std::to_string(clip.frames) +
                                " frames; at least 5 are needed");
  if (4 * tokens > maxFrames())
    throw std::invalid_argument("edit: the clip has " + std::to_string(clip.frames) +
                                " frames; this model was trained on at most " +
                                std::to_string(maxFrames()));
  if (mask.first < 0 || mask.last < mask.first || mask.last >= clip.frames)
    throw std::invalid_argument(
        "edit: mask " + std::to_string(mask.first) + ":" + std::to_string(mask.last) +
        " is outside the clip's frames 0:" + std::to_string(clip.frames - 1));
  // Frame 0 is the root start of the decoding, and frames past 4L are not covered by a token:
  // neither can be regenerated.
  const int last_coverable = MotionCodec::framesForTokens(static_cast<int>(tokens));
  const FrameRange m{std::max(1, mask.first), std::min(mask.last, last_coverable)};
  if (m.last < m.first)
    throw std::invalid_argument(
        "edit: mask " + std::to_string(mask.first) + ":" + std::to_string(mask.last) +
        " covers no frame that can be regenerated (frames 1:" + std::to_string(last_coverable) +
        ")");

  GeneratedMotion out;
  const ResolvedSpecies resolved = resolveSpecies(species, s.table);
  out.species = species;
  out.resolved_as = resolved.table_entry ? resolved.table_entry->id : resolved.name;
  out.plan = resolved.plan;
  out.bones = clipBones(clip);

  // Frame f of the clip is feature row f - 1 of its encoding (motion_codec.h), which is what the
  // token-level request counts in.
  SampleRequests request =
      inpaintingRequest(s.codec->encodeClip(clip), FrameRange{m.first - 1, m.last - 1},
                        tposeTensor(std::vector<BoneLengths>{out.bones}, {out.plan})[0],
                        s.tower->encode({text_prompt}));
  request.seeds = {seed};
  const SampleResult result = Sampler(s.generator, settings.sampler).sample(request);

  const MotionClip decoded =
      s.codec->decodeTokens(result.latents[0], out.bones, rootStartOf(clip, 0));
  MotionClip generated = clip;
  for (int t = 0; t < decoded.frames; ++t) generated.setFrame(t + 1, decoded.frame(t));
  if (settings.foot_cleanup)
    generated =
        cleanFootContacts(generated, out.plan, inPlaceCleanup(settings.cleanup), &out.cleanup);
  out.clip = pasteIntoMask(clip, generated, m);
  requireFinite(out.clip, "edit");
  return out;
}

GeneratedMotion XMoGenModel::transition(const MotionClip& a, const std::string& species_a,
                                        const MotionClip& b, const std::string& species_b,
                                        int bridge_frames, const std::string& prompt, uint64_t seed,
                                        const GenerationSettings& settings) const {
  State& s = *state_;
  settings.sampler.validate();
  const int64_t la = MotionCodec::tokensForFrames(a.frames);
  const int64_t lb = MotionCodec::tokensForFrames(b.frames);
  if (la < 1 || lb < 1)
    throw std::invalid_argument("transition: clips need at least 5 frames (A has " +
                                std::to_string(a.frames) + ", B " + std::to_string(b.frames) + ")");
  if (bridge_frames < 1)
    throw std::invalid_argument("transition: the bridge needs at least 1 frame");
  const int64_t lk = tokensFor(bridge_frames);
  if (4 * (la + lk + lb) > maxFrames())
    throw std::invalid_argument("transition: A, the bridge and B make " +
                                std::to_string(4 * (la + lk + lb)) +
                                " frames; this model was trained on at most " +
                                std::to_string(maxFrames()) + " (shorten the clips or the bridge)");
  // No prompt: the bridge is generated unconditionally (guidance 0 reads only the null text; the
  // conditional half still needs a caption to encode).
  GenerationSettings run = settings;
  std::string text_prompt = "move";
  if (prompt.find_first_not_of(" \t\r\n") != std::string::npos)
    text_prompt = checkPrompt(prompt);
  else
    run.sampler.guidance = 0.0;

  GeneratedMotion out;
  const ResolvedSpecies ra = resolveSpecies(species_a, s.table);
  const ResolvedSpecies rb = resolveSpecies(species_b, s.table);
  out.species = species_a + " -> " + species_b;
  out.resolved_as = (ra.table_entry ? ra.table_entry->id : ra.name) + " -> " +
                    (rb.table_entry ? rb.table_entry->id : rb.name);
  out.plan = ra.plan;
  out.bones = clipBones(a);
  const BoneLengths bones_b = clipBones(b);

  // The T-pose token is A's (edit_requests.h says why); bone lengths are eased to B's over the
  // bridge afterwards, frame by frame.
  const torch::Tensor tpose_a = tposeTensor(std::vector<BoneLengths>{out.bones}, {out.plan})[0];
  TransitionRequest transition =
      transitionRequest(s.codec->encodeClip(a), s.codec->encodeClip(b), bridge_frames, tpose_a,
                        tpose_a, s.tower->encode({text_prompt}), TransitionTpose::kA);
  SampleRequests& request = transition.request;
  request.seeds = {seed};
  const SampleResult result = Sampler(s.generator, run.sampler).sample(request);

  // Frames of the result: A's frames 0..4la, the 4lk bridge frames, B's frames 1..4lb.
  const int fa = static_cast<int>(4 * la), fk = static_cast<int>(4 * lk),
            fb = static_cast<int>(4 * lb);
  const MotionClip decoded = s.codec->decodeTokens(result.latents[0], out.bones, rootStartOf(a, 0));
  MotionClip generated = concatClips(clipFrames(a, {0, 0}), decoded);  // frames 0..fa+fk+fb
  std::vector<BoneLengths> lengths(static_cast<size_t>(generated.frames), out.bones);
  const std::vector<BoneLengths> eased = blendBoneLengths(out.bones, bones_b, fk);
  for (int t = 0; t < fk; ++t) lengths[static_cast<size_t>(fa + 1 + t)] = eased[t];
  for (int t = fa + fk + 1; t < generated.frames; ++t) lengths[static_cast<size_t>(t)] = bones_b;
  generated = withBoneLengths(generated, lengths);
  if (settings.foot_cleanup)
    generated =
        cleanFootContacts(generated, out.plan, inPlaceCleanup(settings.cleanup), &out.cleanup);

  // B continues where the model put it: its frame 1 on the generated frame after the bridge.
  const MotionClip b_part = alignedTo(clipFrames(b, {1, fb}), 0, generated, fa + fk + 1);
  const MotionClip original = concatClips(
      concatClips(clipFrames(a, {0, fa}), clipFrames(generated, {fa + 1, fa + fk})), b_part);
  out.clip = pasteIntoMask(original, generated, {fa + 1, fa + fk});
  requireFinite(out.clip, "transition");
  return out;
}

}  // namespace xmogen
