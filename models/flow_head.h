// The flow head of X-MoGen (DESIGN §4 "Flow head"), MAR/MARDM style: a residual MLP with
// adaptive LayerNorm that predicts the velocity v(z_tau, tau, h) of one latent token from the
// noisy token z_tau, the flow time tau and the token's M-Trans hidden state h.
//
//   x = Linear(z_tau);  c = Linear(h) + MLP(sinusoid(1000 tau))
//   `blocks` times: x += gate * MLP(LN(x) * (1 + scale) + shift), (shift, scale, gate) from SiLU(c)
//   out = Linear(LN(x) * (1 + scale) + shift), (shift, scale) from SiLU(c)
// LayerNorms have no affine parameters (the modulation is the affine part). As in DiT, the
// modulation layers and the output layer start at zero: every block starts as the identity and
// the head's first prediction is v = 0, which keeps the early steps of training stable.
#pragma once

#include <torch/torch.h>

namespace xmogen {

class AdaLnBlockImpl : public torch::nn::Module {
 public:
  explicit AdaLnBlockImpl(int64_t width);
  // x (N, width); silu_c = SiLU(c) (N, width).
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& silu_c);

 private:
  torch::nn::LayerNorm norm_{nullptr};
  torch::nn::Linear modulation_{nullptr};  // -> shift, scale, gate
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr};
};
TORCH_MODULE(AdaLnBlock);

class FlowHeadImpl : public torch::nn::Module {
 public:
  // latent: d; condition: width of h (M-Trans width); width, blocks: the head's size.
  FlowHeadImpl(int64_t latent, int64_t condition, int64_t width, int64_t blocks);
  // z_tau (N, d), tau (N,), h (N, condition) -> v (N, d).
  torch::Tensor forward(const torch::Tensor& z_tau, const torch::Tensor& tau,
                        const torch::Tensor& h);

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
