// A TextTower backed by a TorchScript module (DESIGN §4: "Pluggable: a TorchScript CLIP text
// tower"), for a user's exported text encoder. Our own BPE is out of scope for now, so the module
// takes the ids of our word tokenizer (tokenizer.h):
//
//   forward(ids: Tensor[B, L] int64, padding: Tensor[B, L] bool) -> Tuple[Tensor[B, D], Tensor[B,
//   L, D]]
//
//  - ids: vocabulary ids (0 = <pad>, 1 = <unk>, words from 2), right-padded;
//  - padding: true at padding positions (PyTorch's key_padding_mask convention);
//  - returns the sentence feature s (B, D) and word features W (B, L, D), float32, with the
//    same L. W at padding positions is set to zero here whatever the module returns.
//
// Exported with torch.jit.script or torch.jit.trace (tests/tools/make_text_tower.py writes a tiny
// one). Loading runs the module once on a two-caption probe, so a module with another signature
// is refused at load time with a message saying what was expected, not at the first prompt.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "models/text_encoder.h"
#include "models/tokenizer.h"

namespace torch::jit {
struct Module;
}

namespace xmogen {

class TorchScriptTextTower : public TextTower {
 public:
  // Throws std::runtime_error naming the file: unreadable, not TorchScript, no forward, or
  // outputs other than the signature above.
  TorchScriptTextTower(const std::filesystem::path& module_file, Tokenizer tokenizer);
  ~TorchScriptTextTower() override;

  int64_t width() const override { return width_; }
  TextFeatures encode(const std::vector<std::string>& captions) const override;

  const Tokenizer& tokenizer() const { return tokenizer_; }

 private:
  // Runs the module on ids/padding and checks its outputs against the signature above.
  TextFeatures run(const TokenizedBatch& batch) const;

  std::string file_;
  Tokenizer tokenizer_;
  std::unique_ptr<torch::jit::Module> module_;
  int64_t width_ = 0;
};

}  // namespace xmogen
