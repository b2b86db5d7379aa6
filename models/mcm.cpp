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

torch::Tensor McmImpl::forwardStandardized(const torch::Tensor& latents) {
  if (latents.dim() != 3 || latents.size(2) != latent_ || latents.size(1) == 0)
    throw std::runtime_error("Mcm: expected latents (B, L, " + std::to_string(latent_) +
                             ") with L > 0, got " + c10::str(latents.sizes()));
  // h_n: (layers, B, hidden); the last layer's final state summarises the whole sequence.
  const torch::Tensor final_state = std::get<1>(gru_->forward(latents)).select(0, -1);
  return head_->forward(final_state);
}

torch::Tensor McmImpl::forward(const torch::Tensor& latents) {
  return forwardStandardized(latents) * bone_std_ + bone_mean_;
}

torch::Tensor McmImpl::loss(const torch::Tensor& latents, const torch::Tensor& bones) {
  return torch::mse_loss(forwardStandardized(latents), (bones - bone_mean_) / bone_std_);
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
