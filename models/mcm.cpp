#include "models/mcm.h"

#include <stdexcept>
#include <string>

#include "core/skeleton.h"

namespace xmogen {

namespace nn = torch::nn;

McmImpl::McmImpl(const McmConfig& config, int latent, torch::Tensor bone_mean,
                 torch::Tensor bone_std)
    : latent_(latent) {
  if (config.hidden <= 0 || latent <= 0)
    throw std::runtime_error("Mcm: expected positive mcm.hidden and latent width, got " +
                             std::to_string(config.hidden) + " and " + std::to_string(latent));
  if (!bone_mean.defined()) bone_mean = torch::zeros({kNumBones});
  if (!bone_std.defined()) bone_std = torch::ones({kNumBones});
  if (bone_mean.numel() != kNumBones || bone_std.numel() != kNumBones)
    throw std::runtime_error("Mcm: expected (24,) bone mean and std, got " +
                             c10::str(bone_mean.sizes()) + " and " + c10::str(bone_std.sizes()));
  gru_ = register_module(
      "gru", nn::GRU(nn::GRUOptions(latent, config.hidden).num_layers(1).batch_first(true)));
  head_ = register_module("head", nn::Sequential(nn::Linear(config.hidden, config.hidden),
                                                 nn::ReLU(), nn::Linear(config.hidden, kNumBones)));
  bone_mean_ = register_buffer("bone_mean", bone_mean.to(torch::kFloat32).reshape({kNumBones}));
  bone_std_ = register_buffer("bone_std", bone_std.to(torch::kFloat32).reshape({kNumBones}));
}

torch::Tensor McmImpl::forwardStandardized(const torch::Tensor& latents,
                                           const torch::Tensor& lengths) {
  if (latents.dim() != 3 || latents.size(2) != latent_ || latents.size(1) == 0)
    throw std::runtime_error("Mcm: expected latents (B, L, " + std::to_string(latent_) +
                             ") with L > 0, got " + c10::str(latents.sizes()));
  if (!lengths.defined()) {
    // h_n: (layers, B, hidden); the last layer's final state summarises the whole sequence.
    const torch::Tensor final_state = std::get<1>(gru_->forward(latents)).select(0, -1);
    return head_->forward(final_state);
  }
  const int64_t batch = latents.size(0), length = latents.size(1);
  if (lengths.sizes() != torch::IntArrayRef({batch}) || lengths.scalar_type() != torch::kInt64 ||
      lengths.min().item<int64_t>() < 1 || lengths.max().item<int64_t>() > length)
    throw std::runtime_error("Mcm: expected (" + std::to_string(batch) +
                             ",) int64 lengths in [1, " + std::to_string(length) + "]");
  // The output at step lengths[b] - 1 is the state after reading that row's prefix only.
  const torch::Tensor outputs = std::get<0>(gru_->forward(latents));  // (B, L, hidden)
  const torch::Tensor last = (lengths - 1).view({batch, 1, 1}).expand({batch, 1, outputs.size(2)});
  return head_->forward(outputs.gather(1, last).squeeze(1));
}

torch::Tensor McmImpl::forward(const torch::Tensor& latents) {
  return forwardStandardized(latents) * bone_std_ + bone_mean_;
}

torch::Tensor McmImpl::loss(const torch::Tensor& latents, const torch::Tensor& bones,
                            const torch::Tensor& lengths) {
  return torch::mse_loss(forwardStandardized(latents, lengths), (bones - bone_mean_) / bone_std_);
}

std::pair<torch::Tensor, torch::Tensor> boneStatistics(const torch::Tensor& bones) {
  if (bones.dim() != 2 || bones.size(1) != kNumBones || bones.size(0) == 0)
    throw std::runtime_error("boneStatistics: expected (N, 24) bone lengths, got " +
                             c10::str(bones.sizes()));
  const torch::Tensor mean = bones.mean(0);
  const torch::Tensor std =
      bones.size(0) > 1 ? bones.std(0).clamp_min(0.01) : torch::full_like(mean, 0.01);
  return {mean, std};
}

double rSquared(const torch::Tensor& predicted, const torch::Tensor& target) {
  if (!predicted.sizes().equals(target.sizes()) || target.dim() != 2)
    throw std::runtime_error("rSquared: expected two (N, K) tensors of one shape, got " +
                             c10::str(predicted.sizes()) + " and " + c10::str(target.sizes()));
  const torch::Tensor t = target.to(torch::kFloat64), p = predicted.to(torch::kFloat64);
  const double residual = (t - p).pow(2).sum().item<double>();
  const double total = (t - t.mean(0, true)).pow(2).sum().item<double>();
  if (total <= 0) throw std::runtime_error("rSquared: the target has no spread");
  return 1.0 - residual / total;
}

}  // namespace xmogen
