#include "models/motion_ae.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/motion_clip.h"
#include "core/motion_features.h"
#include "core/skeleton.h"

namespace xmogen {

namespace {

namespace nn = torch::nn;

nn::Conv1d conv(int in, int out, int kernel, int stride = 1, int padding = 0, int dilation = 1) {
  return nn::Conv1d(
      nn::Conv1dOptions(in, out, kernel).stride(stride).padding(padding).dilation(dilation));
}

// Dilations 1, g, g^2, ... for `blocks` blocks (the receptive field grows geometrically).
std::vector<int> dilations(int blocks, int growth) {
  std::vector<int> d;
  int v = 1;
  for (int i = 0; i < blocks; ++i, v *= growth) d.push_back(v);
  return d;
}

void checkConfig(const MotionAeConfig& c) {
  if (c.width <= 0 || c.latent <= 0 || c.res_blocks <= 0 || c.dilation_growth <= 0)
    throw std::runtime_error(
        "MotionAe: expected positive ae.width, ae.latent, ae.res_blocks and ae.dilation_growth");
}

}  // namespace

DilatedResBlockImpl::DilatedResBlockImpl(int channels, int dilation)
    : dilated_(register_module("dilated", conv(channels, channels, 3, 1, dilation, dilation))),
      project_(register_module("project", conv(channels, channels, 1))) {}

torch::Tensor DilatedResBlockImpl::forward(const torch::Tensor& x) {
  return x + project_->forward(torch::relu(dilated_->forward(torch::relu(x))));
}

MotionEncoderImpl::MotionEncoderImpl(const MotionAeConfig& c) {
  checkConfig(c);
  nn::Sequential net;
  net->push_back(conv(kFeatureDim, c.width, 3, 1, 1));
  net->push_back(nn::ReLU());
  for (int stage = 0; stage < 2; ++stage) {
    // Kernel 4, stride 2, padding 1 halves T exactly for even T.
    net->push_back(conv(c.width, c.width, 4, 2, 1));
    for (int d : dilations(c.res_blocks, c.dilation_growth))
      net->push_back(DilatedResBlock(c.width, d));
  }
  net->push_back(conv(c.width, c.latent, 3, 1, 1));
  net_ = register_module("net", net);
}

torch::Tensor MotionEncoderImpl::forward(const torch::Tensor& x) { return net_->forward(x); }

MotionDecoderImpl::MotionDecoderImpl(const MotionAeConfig& c) {
  checkConfig(c);
  nn::Sequential net;
  net->push_back(conv(c.latent, c.width, 3, 1, 1));
  net->push_back(nn::ReLU());
  std::vector<int> reversed = dilations(c.res_blocks, c.dilation_growth);
  std::reverse(reversed.begin(), reversed.end());  // mirror the encoder: wide first
  for (int stage = 0; stage < 2; ++stage) {
    for (int d : reversed) net->push_back(DilatedResBlock(c.width, d));
    // Nearest upsampling + conv rather than a transposed conv: no checkerboard artefacts.
    net->push_back(nn::Upsample(
        nn::UpsampleOptions().scale_factor(std::vector<double>{2.0}).mode(torch::kNearest)));
    net->push_back(conv(c.width, c.width, 3, 1, 1));
  }
  net->push_back(nn::ReLU());
  net->push_back(conv(c.width, c.width, 3, 1, 1));
  net->push_back(nn::ReLU());
  net->push_back(conv(c.width, kFeatureDim, 3, 1, 1));
  net_ = register_module("net", net);
}

torch::Tensor MotionDecoderImpl::forward(const torch::Tensor& z) { return net_->forward(z); }

namespace {

torch::Tensor reconWeights(ReconWeighting weighting) {
  torch::Tensor w = torch::ones({kFeatureDim});
  if (weighting == ReconWeighting::kGroupBalanced)
    for (const auto& g : kFeatureGroups)
      w.slice(0, g[0], g[1]).fill_(static_cast<double>(kFeatureDim) / (4.0 * (g[1] - g[0])));
  return w;
}

}  // namespace

MotionAeImpl::MotionAeImpl(const MotionAeConfig& config, const FeatureStats& stats,
                           std::optional<ReconWeighting> weighting)
    : config_(config),
      mean_(register_buffer("feature_mean", FeatureDecoder(stats).mean())),
      std_(register_buffer("feature_std", FeatureDecoder(stats).std())),
      decoder_features_(mean_, std_) {
  encoder_ = register_module("encoder", MotionEncoder(config));
  bottleneck_ = register_module("bottleneck", makeBottleneck(config));
  decoder_ = register_module("decoder", MotionDecoder(config));
  const ReconWeighting w =
      weighting.value_or(config.recon_weighting == "group_balanced" ? ReconWeighting::kGroupBalanced
                                                                    : ReconWeighting::kUniform);
  recon_weight_ = register_buffer("recon_weight", reconWeights(w));
}

torch::Tensor MotionAeImpl::encodeContinuous(const torch::Tensor& x) {
  if (x.dim() != 3 || x.size(2) != kFeatureDim || x.size(1) <= 0 || x.size(1) % kDownsampling != 0)
    throw std::runtime_error(
        "MotionAe::encode: expected features (B, T, 76) with T a positive multiple of 4, got " +
        c10::str(x.sizes()));
  return encoder_->forward(x.transpose(1, 2)).transpose(1, 2);
}

torch::Tensor MotionAeImpl::encode(const torch::Tensor& x) {
  return bottleneck_->forward(encodeContinuous(x)).z;
}

torch::Tensor MotionAeImpl::decode(const torch::Tensor& z) {
  if (z.dim() != 3 || z.size(2) != config_.latent)
    throw std::runtime_error("MotionAe::decode: expected latents (B, L, " +
                             std::to_string(config_.latent) + "), got " + c10::str(z.sizes()));
  return decoder_->forward(z.transpose(1, 2)).transpose(1, 2);
}

AeOutput MotionAeImpl::forward(const torch::Tensor& x) {
  AeOutput out;
  BottleneckOutput b = bottleneck_->forward(encodeContinuous(x));
  out.z = b.z;
  out.codes = b.codes;
  out.commitment = b.loss;
  out.x_hat = decode(b.z);
  out.recon = ((out.x_hat - x).pow(2) * recon_weight_).mean();
  out.morph = morphLoss(decoder_features_, out.x_hat, x);
  out.loss = out.recon + config_.morph_weight * out.morph + out.commitment;
  if (config_.foot_weight > 0) {
    out.foot = footContactLoss(decoder_features_, out.x_hat, x);
    out.loss = out.loss + config_.foot_weight * out.foot;
  } else {
    out.foot = torch::zeros({}, out.recon.options());
  }
  return out;
}

torch::Tensor morphLoss(const FeatureDecoder& decoder, const torch::Tensor& a,
                        const torch::Tensor& b) {
  // Bone lengths are invariant to the per-frame heading and root translation, so the local
  // (facing-frame) decoding suffices: same value and gradient as the world positions, without
  // the cumulative sums that would couple every frame's gradient to all earlier frames.
  const torch::Tensor diff = featureBoneLengths(decoder, a) - featureBoneLengths(decoder, b);
  return diff.pow(2).sum(-1).mean();
}

torch::Tensor footContactLoss(const FeatureDecoder& decoder, const torch::Tensor& x_hat,
                              const torch::Tensor& x) {
  using torch::indexing::None;
  using torch::indexing::Slice;
  if (x.size(1) < 2) return torch::zeros({}, x_hat.options());
  // The foot joints of either plan (footJoints: human ankles and toes, quadruped hind and fore
  // paws): a batch mixes plans, and a human's wrists are seldom low and still.
  static const std::vector<int64_t> kStanding = [] {
    std::vector<int64_t> j;
    for (BodyPlan plan : {BodyPlan::kBiped, BodyPlan::kQuadruped})
      for (int f : footJoints(plan))
        if (std::find(j.begin(), j.end(), f) == j.end()) j.push_back(f);
    return j;
  }();
  const torch::Tensor joints = torch::tensor(kStanding, torch::kLong).to(x.device());
  torch::Tensor truth;
  {
    torch::NoGradGuard no_grad;
    truth = decoder.positions(x).index_select(2, joints);  // (B, T, J, 3)
  }
  const torch::Tensor made = decoder.positions(x_hat).index_select(2, joints);
  auto horizontalStep = [](const torch::Tensor& p) {
    const torch::Tensor d = p.index({Slice(), Slice(1)}) - p.index({Slice(), Slice(None, -1)});
    return d.index({"...", Slice(None, None, 2)});  // x and z
  };
  torch::Tensor mask;
  {
    torch::NoGradGuard no_grad;
    const torch::Tensor y = truth.index({"...", 1});                   // (B, T, J)
    const torch::Tensor low = y - std::get<0>(y.min(1, true)) < 0.03;  // near its lowest
    const torch::Tensor still = horizontalStep(truth).norm(2, -1) < 0.005;
    mask = (still & low.index({Slice(), Slice(1)}) & low.index({Slice(), Slice(None, -1)}))
               .to(x_hat.scalar_type());
  }
  const torch::Tensor speed2 = horizontalStep(made).pow(2).sum(-1) * double(kFps * kFps);
  return (speed2 * mask).sum() / mask.sum().clamp_min(1.0);
}

}  // namespace xmogen
