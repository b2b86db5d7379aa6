#include "models/bundle_parts.h"

#include <stdexcept>
#include <string>

#include "models/tensor_file.h"

namespace xmogen {

namespace {

std::string manifestOf(const Bundle& bundle) { return (bundle.dir() / "manifest.json").string(); }

void requirePart(const Bundle& bundle, const std::string& part, const std::string& stage) {
  if (!bundle.hasPart(part))
    throw std::runtime_error(bundle.dir().string() + ": the bundle has no '" + part +
                             "' part (run `xmogen train " + stage + "`)");
}

const torch::Tensor& savedTensor(const TensorMap& tensors, const Bundle& bundle,
                                 const std::string& part, const std::string& name, int dims) {
  const auto it = tensors.find(name);
  if (it == tensors.end() || it->second.dim() != dims)
    throw std::runtime_error(bundle.dir().string() + ": part '" + part + "' has no " +
                             std::to_string(dims) + "-d tensor '" + name + "'");
  return it->second;
}

}  // namespace

ModelConfig bundleConfig(const Bundle& bundle) {
  return parseModelConfig(bundle.config().dump(), manifestOf(bundle) + ": config");
}

SpeciesTable bundleSpecies(const Bundle& bundle) {
  return SpeciesTable::parse(bundle.species().dump(), manifestOf(bundle) + ": species");
}

Cgae loadCgaePart(const Bundle& bundle, const CgaeConfig& config) {
  requirePart(bundle, "cgae", "cgae");
  TensorMap saved = bundle.tensors("cgae");
  Cgae model(config);
  model->reserveAnchors(savedTensor(saved, bundle, "cgae", "anchors", 2).size(0));
  // A CGAE saved before the neck, legs and tail cues (models/cgae.h) has one size cue per anchor
  // and one weight: it loads as size-only cues (its new names' size cues now read comparatives
  // against the animal they name, core/gloss_body_cues.h).
  if (auto cue = saved.find("anchor_cue"), alpha = saved.find("cue_alpha");
      cue != saved.end() && alpha != saved.end() && cue->second.dim() == 1 &&
      alpha->second.dim() == 0) {
    auto cues = torch::zeros({cue->second.size(0), kNumBodyCues});
    cues.select(1, kCueSize).copy_(cue->second);
    auto alphas = torch::zeros({kNumBodyCues});
    alphas[kCueSize] = alpha->second;
    cue->second = cues;
    alpha->second = alphas;
  }
  loadModuleTensors(*model, saved, (bundle.dir() / "cgae.safetensors").string());
  model->eval();
  return model;
}

LengthEstimator loadLengthPart(const Bundle& bundle, int64_t text_width) {
  requirePart(bundle, "length", "gen");
  const TensorMap saved = bundle.tensors("length");
  const torch::Tensor range =
      savedTensor(saved, bundle, "length", "token_range", 1).to(torch::kInt64);
  LengthRange r;
  if (range.numel() == 2) {
    r.min_tokens = static_cast<int>(range[0].item<int64_t>());
    r.max_tokens = static_cast<int>(range[1].item<int64_t>());
  }
  if (range.numel() != 2 || r.min_tokens < 1 || r.max_tokens < r.min_tokens)
    throw std::runtime_error(bundle.dir().string() +
                             ": part 'length': token_range must be (min, max) tokens, min >= 1");
  LengthEstimatorOptions options;
  options.hidden = savedTensor(saved, bundle, "length", "fc1.weight", 2).size(0);
  LengthEstimator model(text_width, r, options);
  bundle.loadInto("length", *model);
  model->eval();
  return model;
}

}  // namespace xmogen
