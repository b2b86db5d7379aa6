// Sizes and training settings of every X-MoGen part (DESIGN §4), loaded from
// resources/configs/NAME.json: `tiny` (tests, trains in seconds), `default` (the shipped model,
// CPU-trainable), `paper` (MARDM-scale widths, for a GPU). Plain structs, as pytorch/examples do.
//
// Validity rules (loadModelConfig refuses anything else, naming the file and the field):
//  1. every width, layer count, head count and step count is a positive integer;
//  2. transformer widths are divisible by their head counts;
//  3. learning rates, betas and loss weights are finite and >= 0; ema_decay in [0, 1).
#pragma once

#include <filesystem>
#include <string>

namespace xmogen {

struct TextEncoderConfig {
  int width = 64;  // token embedding / model width
  int layers = 2;
  int heads = 4;
  int max_words = 32;      // captions are cut to this many tokens
  int min_word_count = 1;  // vocabulary: words seen fewer times map to <unk>
  double dropout = 0.1;
};

struct CgaeConfig {
  int hidden = 64;  // graph-convolution width
  int layers = 3;
  int latent = 16;     // z dimension
  double beta = 1e-3;  // KL weight
};

struct MotionAeConfig {
  int width = 128;     // conv channels
  int latent = 64;     // d: latent token width
  int res_blocks = 2;  // dilated residual blocks per stage
  int dilation_growth = 3;
  double morph_weight = 0.5;  // lambda of the bone-length loss
  // lambda of the foot-contact loss (models/motion_ae.h footContactLoss); 0 = the paper's AE.
  double foot_weight = 0;
  // "uniform": plain MSE over the 76 features (the paper's loss); "group_balanced": each of the
  // four feature groups gets a quarter of the loss (root yaw and velocity are otherwise learned
  // last: see models/motion_ae.h).
  std::string recon_weighting = "uniform";
  // Bottleneck for the compressor comparison: "none" (the AE of the method), "vq", "fsq", "rvq".
  std::string bottleneck = "none";
  int codebook_size = 512;
  int rvq_levels = 4;
  int fsq_levels = 8;  // quantisation levels per FSQ channel
};

struct McmConfig {
  int hidden = 128;  // GRU width
};

struct MTransConfig {
  int width = 256;
  int layers = 4;
  int heads = 4;
  int ffn = 1024;
  double dropout = 0.1;
  double cond_drop = 0.1;  // text -> null for classifier-free guidance
  // Ablations (issue 5); the defaults are the method. use_words false: the text memory is the
  // sentence feature s alone; use_tpose false: no T-pose token in the sequence.
  bool use_words = true;
  bool use_tpose = true;
  // How the text reaches the blocks (models/generator.h): "cross" (the method: cross-attention
  // to [s; W]) or "adaln" (the MARDM-like baseline: no cross-attention, the sentence feature s
  // modulates every block through AdaLN; W and use_words are then unused).
  std::string text_mode = "cross";
};

struct FlowHeadConfig {
  int width = 512;
  int blocks = 4;             // AdaLN residual blocks
  int draws = 4;              // (tau, noise) draws per masked token per step
  double guide_weight = 0.1;  // lambda of the MCM guidance loss
};

struct TrainConfig {
  int batch = 64;
  double lr = 2e-4;
  int warmup_steps = 500;
  double weight_decay = 0.01;
  double grad_clip = 1.0;
  double ema_decay = 0.999;
  int log_every = 50;
  int checkpoint_every = 1000;
  int window_frames = 64;  // AE and MCM training crops (multiple of 4: two stride-2 stages)
  // Stage 2 trains on whole clips (models/gen_training.h); a clip of more feature rows gives a
  // random window of this many (multiple of 4). 196 covers the zoo's clips (at most 200 frames)
  // and HumanML3D's, as in MARDM.
  int gen_max_frames = 196;
  // Steps per stage for `train all`.
  int textenc_steps = 2000, cgae_steps = 2000, ae_steps = 20000, mcm_steps = 2000,
      gen_steps = 40000;
};

struct SampleConfig {
  int iterations = 10;          // R
  int ode_steps = 8;            // N
  double guidance = 3.0;        // omega
  std::string solver = "heun";  // "euler" or "heun"
  double temperature = 1.0;     // scale of the flow head's starting noise (chosen on val)
  std::string guidance_schedule = "constant";  // or "linear" (models/sampler.h)
};

struct ModelConfig {
  std::string name;
  TextEncoderConfig text;
  CgaeConfig cgae;
  MotionAeConfig ae;
  McmConfig mcm;
  MTransConfig mtrans;
  FlowHeadConfig flow;
  TrainConfig train;
  SampleConfig sample;
};

// Throws std::runtime_error "<file>: <field>: <problem>".
ModelConfig loadModelConfig(const std::filesystem::path& path);
// The same rules for JSON text (a bundle manifest's config); `where` names it in messages.
ModelConfig parseModelConfig(const std::string& text, const std::string& where);
// resources/configs/NAME.json; an unknown name lists the configs that exist.
ModelConfig builtinModelConfig(const std::string& name);
// The config as JSON text (stored in bundle manifests).
std::string modelConfigJson(const ModelConfig& config);

}  // namespace xmogen
