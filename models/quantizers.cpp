#include "models/quantizers.h"

#include <cmath>
#include <stdexcept>

namespace xmogen {

namespace {

void checkLatents(const torch::Tensor& z, int64_t dim, const char* who) {
  if (z.dim() != 3 || z.size(2) != dim)
    throw std::runtime_error(std::string(who) + ": expected latents of shape (B, L, " +
                             std::to_string(dim) + "), got " + c10::str(z.sizes()));
}

// Rows of `pool` picked at random (with repetition when the pool is smaller than `count`),
// plus a little noise so that repeated rows become distinct codes.
torch::Tensor randomRows(const torch::Tensor& pool, int64_t count) {
  const torch::Tensor index = torch::randint(pool.size(0), {count}, torch::kInt64);
  const torch::Tensor rows = pool.index_select(0, index);
  const double scale = 0.01 * (pool.std().item<double>() + 1e-6);
  return rows + scale * torch::randn_like(rows);
}

}  // namespace

BottleneckOutput IdentityBottleneckImpl::forward(const torch::Tensor& z) {
  return {z, torch::zeros({}, z.options()), {}};
}

// ---- VQ ----------------------------------------------------------------------------------

VectorQuantizerImpl::VectorQuantizerImpl(int codebook_size, int dim, double commitment,
                                         double decay)
    : codebook_size_(codebook_size), dim_(dim), commitment_(commitment), decay_(decay) {
  if (codebook_size <= 0 || dim <= 0)
    throw std::runtime_error("VectorQuantizer: expected a positive codebook size and width, got " +
                             std::to_string(codebook_size) + " x " + std::to_string(dim));
  codebook_ = register_buffer("codebook", torch::randn({codebook_size, dim}));
  code_sum_ = register_buffer("code_sum", codebook_.clone());
  code_count_ = register_buffer("code_count", torch::ones({codebook_size}));
  initialised_ = register_buffer("initialised", torch::zeros({}));
}

torch::Tensor VectorQuantizerImpl::nearest(const torch::Tensor& flat) const {
  torch::NoGradGuard no_grad;
  // ||z - e||^2 = ||z||^2 - 2 z.e + ||e||^2; the ||z||^2 term does not change the argmin.
  const torch::Tensor dist =
      codebook_.pow(2).sum(1).unsqueeze(0) - 2.0 * torch::matmul(flat, codebook_.t());
  return dist.argmin(1);
}

void VectorQuantizerImpl::initialise(const torch::Tensor& flat) {
  const torch::Tensor rows = randomRows(flat, codebook_size_);
  codebook_.copy_(rows);
  code_sum_.copy_(rows);
  code_count_.fill_(1.0);
  initialised_.fill_(1.0);
}

void VectorQuantizerImpl::emaUpdate(const torch::Tensor& flat, const torch::Tensor& index) {
  const torch::Tensor onehot = torch::zeros({flat.size(0), codebook_size_}, flat.options())
                                   .scatter_(1, index.unsqueeze(1), 1.0);
  const torch::Tensor batch_sum = torch::matmul(onehot.t(), flat);  // (K, d)
  const torch::Tensor batch_count = onehot.sum(0);                  // (K,)
  last_usage_ = (batch_count > 0).to(torch::kFloat32).mean().item<double>();
  code_sum_.mul_(decay_).add_(batch_sum, 1.0 - decay_);
  code_count_.mul_(decay_).add_(batch_count, 1.0 - decay_);
  // A code whose EMA count fell below one assignment per batch is dead: re-seed it from the
  // current encoder outputs (T2M-GPT's reset), so the whole codebook stays in use.
  const torch::Tensor alive = (code_count_ >= 1.0).to(flat.dtype()).unsqueeze(1);
  const torch::Tensor updated = code_sum_ / code_count_.clamp_min(1e-6).unsqueeze(1);
  const torch::Tensor fresh = randomRows(flat, codebook_size_);
  codebook_.copy_(alive * updated + (1.0 - alive) * fresh);
  // Re-seeded codes restart their statistics at one assignment of the new vector.
  code_sum_.copy_(alive * code_sum_ + (1.0 - alive) * fresh);
  code_count_.copy_(alive.squeeze(1) * code_count_ + (1.0 - alive.squeeze(1)));
}

BottleneckOutput VectorQuantizerImpl::forward(const torch::Tensor& z) {
  checkLatents(z, dim_, "VectorQuantizer");
  const torch::Tensor flat = z.reshape({-1, dim_});
  torch::Tensor index;
  {
    torch::NoGradGuard no_grad;
    const torch::Tensor detached = flat.detach();
    if (is_training() && initialised_.item<double>() == 0.0) initialise(detached);
    index = nearest(detached);
    if (is_training()) emaUpdate(detached, index);
  }
  const torch::Tensor q = codebook_.index_select(0, index).view(z.sizes());
  const torch::Tensor loss = commitment_ * torch::mse_loss(z, q.detach());
  return {z + (q - z).detach(), loss, index.view({z.size(0), z.size(1)})};
}

// ---- RVQ ---------------------------------------------------------------------------------

ResidualVqImpl::ResidualVqImpl(int stages, int codebook_size, int dim, double commitment) {
  if (stages <= 0)
    throw std::runtime_error("ResidualVq: expected at least one stage, got " +
                             std::to_string(stages));
  for (int k = 0; k < stages; ++k)
    stages_.push_back(register_module("stage" + std::to_string(k),
                                      VectorQuantizer(codebook_size, dim, commitment)));
}

BottleneckOutput ResidualVqImpl::forward(const torch::Tensor& z) {
  // Each stage sees the residual of the (non-straight-through) sum so far, so stage k learns
  // the detail stages 0..k-1 missed; the straight-through estimator is applied once, on the
  // total, so the encoder gradient is exactly that of the identity.
  torch::Tensor residual = z;
  torch::Tensor total = torch::zeros_like(z);
  torch::Tensor loss = torch::zeros({}, z.options());
  std::vector<torch::Tensor> codes;
  for (VectorQuantizer& stage : stages_) {
    BottleneckOutput out = stage->forward(residual);
    const torch::Tensor q = out.z.detach();  // the stage's codes (value of the ST output)
    loss = loss + out.loss;
    total = total + q;
    residual = residual - q;
    codes.push_back(out.codes);
  }
  return {z + (total - z).detach(), loss, torch::stack(codes, 2)};
}

// ---- FSQ ---------------------------------------------------------------------------------

FsqImpl::FsqImpl(std::vector<int> levels) : levels_(std::move(levels)) {
  if (levels_.empty())
    throw std::runtime_error("Fsq: expected one level count per latent channel, got none");
  const int d = static_cast<int>(levels_.size());
  torch::Tensor half_width = torch::empty({d}), offset = torch::empty({d}),
                shift = torch::empty({d}), half_level = torch::empty({d});
  constexpr double kEps = 1e-3;
  for (int c = 0; c < d; ++c) {
    const int l = levels_[c];
    if (l < 2)
      throw std::runtime_error("Fsq: expected at least 2 levels per channel, channel " +
                               std::to_string(c) + " has " + std::to_string(l));
    // tanh(z + shift) * half_l - offset spans (-floor(l/2), ceil(l/2) - 1) + rounding margin:
    // exactly l integers after rounding, for odd and even l alike.
    const double half_l = (l - 1) * (1.0 + kEps) / 2.0;
    const double off = (l % 2 == 0) ? 0.5 : 0.0;
    half_level[c] = half_l;
    offset[c] = off;
    shift[c] = std::atanh(off / half_l);
    half_width[c] = static_cast<double>(l / 2);
  }
  half_width_ = register_buffer("half_width", half_width);
  offset_ = register_buffer("offset", offset);
  shift_ = register_buffer("shift", shift);
  half_level_ = register_buffer("half_level", half_level);
}

BottleneckOutput FsqImpl::forward(const torch::Tensor& z) {
  checkLatents(z, static_cast<int64_t>(levels_.size()), "Fsq");
  const torch::Tensor bounded = torch::tanh(z + shift_) * half_level_ - offset_;
  const torch::Tensor rounded = bounded + (torch::round(bounded) - bounded).detach();
  const torch::Tensor codes = (torch::round(bounded).detach() + half_width_).to(torch::kInt64);
  return {rounded / half_width_, torch::zeros({}, z.options()), codes};
}

std::shared_ptr<BottleneckImpl> makeBottleneck(const MotionAeConfig& config) {
  if (config.bottleneck == "none") return std::make_shared<IdentityBottleneckImpl>();
  if (config.bottleneck == "vq")
    return std::make_shared<VectorQuantizerImpl>(config.codebook_size, config.latent);
  if (config.bottleneck == "rvq")
    return std::make_shared<ResidualVqImpl>(config.rvq_levels, config.codebook_size, config.latent);
  if (config.bottleneck == "fsq")
    return std::make_shared<FsqImpl>(std::vector<int>(config.latent, config.fsq_levels));
  throw std::runtime_error("ae.bottleneck: expected one of none, vq, fsq, rvq, got '" +
                           config.bottleneck + "'");
}

}  // namespace xmogen
