#include "models/ae_training.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "core/motion_features.h"

namespace xmogen {

namespace {

double clipAndStep(torch::optim::Optimizer& optimizer, const torch::Tensor& loss,
                   double grad_clip) {
  optimizer.zero_grad();
  loss.backward();
  std::vector<torch::Tensor> params;
  for (const auto& group : optimizer.param_groups())
    for (const auto& p : group.params()) params.push_back(p);
  if (grad_clip > 0) torch::nn::utils::clip_grad_norm_(params, grad_clip);
  optimizer.step();
  const double value = loss.item<double>();
  if (!std::isfinite(value))
    throw std::runtime_error("training: the loss is not finite (" + std::to_string(value) +
                             "); lower the learning rate");
  return value;
}

void checkSteps(int steps, const char* who) {
  if (steps <= 0)
    throw std::runtime_error(std::string(who) + ": expected a positive step count, got " +
                             std::to_string(steps));
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

std::unique_ptr<torch::optim::AdamW> makeAdamW(const std::vector<torch::Tensor>& parameters,
                                               const TrainConfig& train) {
  return std::make_unique<torch::optim::AdamW>(parameters, torch::optim::AdamWOptions(train.lr)
                                                               .betas(std::make_tuple(0.9, 0.99))
                                                               .weight_decay(train.weight_decay));
}

double learningRateAt(const TrainConfig& train, int step, int total_steps) {
  if (train.warmup_steps > 0 && step < train.warmup_steps)
    return train.lr * (step + 1) / train.warmup_steps;
  const int decay_steps = std::max(1, total_steps - train.warmup_steps);
  const double progress =
      std::min(1.0, static_cast<double>(step - train.warmup_steps) / decay_steps);
  constexpr double kFloor = 0.1;  // the last steps still learn
  return train.lr * (kFloor + (1.0 - kFloor) * 0.5 * (1.0 + std::cos(M_PI * progress)));
}

void setLearningRate(torch::optim::Optimizer& optimizer, double lr) {
  for (auto& group : optimizer.param_groups()) group.options().set_lr(lr);
}

double aeTrainStep(MotionAe& ae, torch::optim::Optimizer& optimizer, const Batch& batch,
                   double grad_clip) {
  ae->train();
  const AeOutput out = ae->forward(batch.features);
  return clipAndStep(optimizer, out.loss, grad_clip);
}

double mcmTrainStep(Mcm& mcm, MotionAe& frozen_ae, torch::optim::Optimizer& optimizer,
                    const Batch& batch, double grad_clip) {
  frozen_ae->eval();
  mcm->train();
  torch::Tensor latents;
  {
    torch::NoGradGuard no_grad;
    latents = frozen_ae->encode(batch.features);
  }
  return clipAndStep(optimizer, mcm->loss(latents, batch.bones), grad_clip);
}

TrainHistory trainMotionAe(MotionAe& ae, const MotionData& data, const TrainConfig& train,
                           int steps, uint64_t seed) {
  checkSteps(steps, "trainMotionAe");
  auto optimizer = makeAdamW(ae->parameters(), train);
  torch::Generator generator = makeGenerator(seed);
  TrainHistory history;
  const auto start = std::chrono::steady_clock::now();
  for (int step = 0; step < steps; ++step) {
    setLearningRate(*optimizer, learningRateAt(train, step, steps));
    const Batch batch = data.sampleBatch(train.batch, train.window_frames, generator);
    history.loss.push_back(aeTrainStep(ae, *optimizer, batch, train.grad_clip));
  }
  history.seconds_per_step = secondsSince(start) / steps;
  ae->eval();
  return history;
}

Mcm makeMcm(const McmConfig& config, const MotionAe& ae, const MotionData& data) {
  std::vector<torch::Tensor> bones;
  for (size_t i = 0; i < data.size(); ++i) bones.push_back(data.item(i).bones);
  const auto [mean, std] = boneStatistics(torch::stack(bones));
  return Mcm(config, ae->config().latent, mean, std);
}

TrainHistory trainMcm(Mcm& mcm, MotionAe& ae, const MotionData& data, const TrainConfig& train,
                      int steps, uint64_t seed) {
  checkSteps(steps, "trainMcm");
  for (torch::Tensor& p : ae->parameters()) p.set_requires_grad(false);
  auto optimizer = makeAdamW(mcm->parameters(), train);
  torch::Generator generator = makeGenerator(seed);
  TrainHistory history;
  const auto start = std::chrono::steady_clock::now();
  for (int step = 0; step < steps; ++step) {
    setLearningRate(*optimizer, learningRateAt(train, step, steps));
    const Batch batch = data.sampleBatch(train.batch, train.window_frames, generator);
    history.loss.push_back(mcmTrainStep(mcm, ae, *optimizer, batch, train.grad_clip));
  }
  history.seconds_per_step = secondsSince(start) / steps;
  mcm->eval();
  return history;
}

ReconstructionReport evaluateReconstruction(MotionAe& ae, const MotionData& held_out,
                                            const MotionData& train) {
  torch::NoGradGuard no_grad;
  ae->eval();
  std::vector<torch::Tensor> train_rows;
  for (size_t i = 0; i < train.size(); ++i) train_rows.push_back(train.item(i).features);
  const torch::Tensor mean = torch::cat(train_rows).mean(0);  // (76,)
  ReconstructionReport r;
  double ae_sum = 0, mean_sum = 0;
  for (size_t i = 0; i < held_out.size(); ++i) {
    if (held_out.item(i).rows() < MotionAeImpl::kDownsampling) continue;
    const torch::Tensor x = held_out.wholeClip(i).features;
    const torch::Tensor x_hat = ae->decode(ae->encode(x));
    ae_sum += (x_hat - x).pow(2).sum().item<double>();
    mean_sum += (x - mean).pow(2).sum().item<double>();
    r.rows += static_cast<int>(x.size(1));
    ++r.clips;
  }
  if (r.clips == 0) throw std::runtime_error("evaluateReconstruction: no held-out clip of 4 rows");
  const double values = static_cast<double>(r.rows) * kFeatureDim;
  r.ae_mse = ae_sum / values;
  r.mean_clip_mse = mean_sum / values;
  return r;
}

std::pair<torch::Tensor, torch::Tensor> predictBones(Mcm& mcm, MotionAe& ae,
                                                     const MotionData& held_out) {
  torch::NoGradGuard no_grad;
  ae->eval();
  mcm->eval();
  std::vector<torch::Tensor> predicted, target;
  for (size_t i = 0; i < held_out.size(); ++i) {
    if (held_out.item(i).rows() < MotionAeImpl::kDownsampling) continue;
    const Batch b = held_out.wholeClip(i);
    predicted.push_back(mcm->forward(ae->encode(b.features)));
    target.push_back(b.bones);
  }
  if (predicted.empty()) throw std::runtime_error("predictBones: no held-out clip of 4 rows");
  return {torch::cat(predicted), torch::cat(target)};
}

}  // namespace xmogen
