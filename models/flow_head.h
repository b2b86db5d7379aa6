// The flow head of X-MoGen (DESIGN §4 "Flow head"), MAR/MARDM style: a residual MLP with
// adaptive LayerNorm that predicts the velocity v(z_tau, tau, h) of one latent token from the
// noisy token z_tau, the flow time tau and the token's M-Trans hidden state h.
//
//   x = Linear(z_tau);  c = Linear(h) + MLP(sinusoid(1000 tau))
//   `blocks` times: x += gate * MLP(LN(x) * (1 + scale) + shift), (shift, scale, gate) from SiLU(c)
//   out = Linear(LN(x) * (1 + scale) + shift), (shift, scale) from SiLU(c)
// Inference (FlowHeadImpl::inference): during the ODE of one token h is fixed, and one call
// evaluates all its rows at the same tau, so the fast path computes Linear(h) once per token
// (FlowHeadContext), the time MLP once per call (one row, broadcast), and every block's and the
// final modulation in one GEMM over the stacked weights (they all read SiLU(c)). The z_tau input
// projection is computed once for rows that share z (the two CFG halves). Same maths as
// forward() up to float rounding (tests/models/sampler_test.cpp checks 1e-5).
// LayerNorms have no affine parameters (the modulation is the affine part). As in DiT, the
// modulation layers and the output layer start at zero: every block starts as the identity and
// the head's first prediction is v = 0, which keeps the early steps of training stable.
#pragma once

#include <torch/torch.h>

#include <vector>

namespace xmogen {

class AdaLnBlockImpl : public torch::nn::Module {
 public:
  explicit AdaLnBlockImpl(int64_t width);
  // x (N, width); silu_c = SiLU(c) (N, width).
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& silu_c);

 private:
  friend class FlowHeadImpl;
  torch::nn::LayerNorm norm_{nullptr};
  torch::nn::Linear modulation_{nullptr};  // -> shift, scale, gate
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr};
};
TORCH_MODULE(AdaLnBlock);

class FlowHeadImpl;

// The head's weights arranged for inference (see above), a snapshot: build it again after the
// weights change. Built by FlowHeadImpl::inference(); use under InferenceMode or NoGrad.
class FlowHeadInference {
 public:
  // Per-token condition projection Linear(h): h (N, condition) -> (N, width).
  torch::Tensor context(const torch::Tensor& h) const;
  // v (copies * N, d) of z_tau (N, d) at one tau, for context rows (copies * N, width): row
  // k * N + i of the output is token i under context row k * N + i (copies = 2: the CFG halves
  // [cond; uncond] on the same z).
  torch::Tensor velocity(const torch::Tensor& z_tau, double tau, const torch::Tensor& context,
                         int64_t copies = 1) const;

 private:
  friend class FlowHeadImpl;
  int64_t width_ = 0, blocks_ = 0;
  torch::Tensor input_w_, input_b_, condition_w_, condition_b_;
  torch::Tensor time1_w_, time1_b_, time2_w_, time2_b_;
  torch::Tensor modulation_w_, modulation_b_;  // stacked (3 blocks + 2) * width rows, 1 + scale
  std::vector<torch::Tensor> fc1_w_, fc1_b_, fc2_w_, fc2_b_;
  torch::Tensor output_w_, output_b_;
};

class FlowHeadImpl : public torch::nn::Module {
 public:
  // latent: d; condition: width of h (M-Trans width); width, blocks: the head's size.
  FlowHeadImpl(int64_t latent, int64_t condition, int64_t width, int64_t blocks);
  // z_tau (N, d), tau (N,), h (N, condition) -> v (N, d).
  torch::Tensor forward(const torch::Tensor& z_tau, const torch::Tensor& tau,
                        const torch::Tensor& h);
  // The inference arrangement of the current weights (a copy of the stacked modulations).
  FlowHeadInference inference() const;

 private:
  torch::nn::Linear input_{nullptr}, condition_{nullptr};
  torch::nn::Linear time_fc1_{nullptr}, time_fc2_{nullptr};
  torch::nn::ModuleList blocks_{nullptr};
  torch::nn::LayerNorm final_norm_{nullptr};
  torch::nn::Linear final_modulation_{nullptr}, output_{nullptr};
};
TORCH_MODULE(FlowHead);

// Sinusoidal embedding (N,) -> (N, width) of "Attention is all you need", on tau scaled by 1000
// so the frequencies resolve the [0, 1] range as they do diffusion's 1000 integer steps.
torch::Tensor timestepEmbedding(const torch::Tensor& tau, int64_t width);

}  // namespace xmogen
