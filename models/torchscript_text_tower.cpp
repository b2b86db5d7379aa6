#include "models/torchscript_text_tower.h"

#include <stdexcept>

#include <torch/script.h>

namespace xmogen {

namespace {

std::string shapeOf(const torch::Tensor& t) {
  std::string s = "(";
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + ")";
}

}  // namespace

TorchScriptTextTower::TorchScriptTextTower(const std::filesystem::path& module_file,
                                           Tokenizer tokenizer)
    : file_(module_file.string()), tokenizer_(std::move(tokenizer)) {
  if (!std::filesystem::is_regular_file(module_file))
    throw std::runtime_error(file_ + ": no such TorchScript file");
  try {
    module_ = std::make_unique<torch::jit::Module>(torch::jit::load(file_, torch::kCPU));
  } catch (const c10::Error& e) {
    throw std::runtime_error(file_ + ": not a loadable TorchScript module (" +
                             e.what_without_backtrace() + ")");
  }
  if (!module_->find_method("forward"))
    throw std::runtime_error(file_ + ": the module has no forward method");
  module_->eval();
  // Probe: two captions of different lengths, so a module that ignores the padding mask or
  // returns the wrong shapes is caught now. Built from ids directly: the vocabulary may be tiny.
  const int64_t word = tokenizer_.vocabulary().size() > Vocabulary::kNumSpecial
                           ? Vocabulary::kNumSpecial
                           : Vocabulary::kUnk;
  TokenizedBatch probe;
  probe.ids = torch::tensor({word, word, word, Vocabulary::kPad}, torch::kInt64).view({2, 2});
  probe.padding = torch::tensor({false, false, false, true}, torch::kBool).view({2, 2});
  width_ = run(probe).sentence.size(1);
}

TorchScriptTextTower::~TorchScriptTextTower() = default;

TextFeatures TorchScriptTextTower::run(const TokenizedBatch& batch) const {
  const int64_t b = batch.ids.size(0), l = batch.ids.size(1);
  const std::string expected =
      "expected forward(ids: Tensor[B, L] int64, padding: Tensor[B, L] bool) -> "
      "(Tensor[B, D], Tensor[B, L, D]) float32";
  torch::jit::IValue out;
  {
    torch::NoGradGuard no_grad;
    try {
      out = module_->forward({batch.ids, batch.padding});
    } catch (const c10::Error& e) {
      throw std::runtime_error(file_ + ": forward failed (" + expected +
                               "): " + e.what_without_backtrace());
    }
  }
  if (!out.isTuple() || out.toTuple()->elements().size() != 2 ||
      !out.toTuple()->elements()[0].isTensor() || !out.toTuple()->elements()[1].isTensor())
    throw std::runtime_error(file_ + ": forward returned " + out.tagKind() + "; " + expected);
  TextFeatures f;
  f.sentence = out.toTuple()->elements()[0].toTensor();
  f.words = out.toTuple()->elements()[1].toTensor();
  const bool ok = f.sentence.dim() == 2 && f.sentence.size(0) == b && f.words.dim() == 3 &&
                  f.words.size(0) == b && f.words.size(1) == l &&
                  f.words.size(2) == f.sentence.size(1) && f.sentence.size(1) > 0 &&
                  f.sentence.scalar_type() == torch::kFloat32 &&
                  f.words.scalar_type() == torch::kFloat32;
  if (!ok)
    throw std::runtime_error(file_ + ": forward on ids " + shapeOf(batch.ids) + " returned " +
                             shapeOf(f.sentence) + " and " + shapeOf(f.words) + "; " + expected);
  if (width_ != 0 && f.sentence.size(1) != width_)
    throw std::runtime_error(file_ + ": forward returned width " +
                             std::to_string(f.sentence.size(1)) + ", not the " +
                             std::to_string(width_) + " it returned when loaded");
  f.words = f.words.masked_fill(batch.padding.unsqueeze(-1), 0.0);
  f.padding = batch.padding;
  return f;
}

TextFeatures TorchScriptTextTower::encode(const std::vector<std::string>& captions) const {
  return run(tokenizer_.encodeBatch(captions));
}

}  // namespace xmogen
