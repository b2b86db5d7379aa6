// TrainLoop checkpoints: one safetensors file (models/tensor_file.h), written atomically, so a
// kill at any moment leaves the previous checkpoint whole. Layout:
//   model/MODULE/TENSOR   parameters and buffers of each trained module
//   ema/MODULE/TENSOR     their EMA (when enabled)
//   optimizer             U8: AdamW's state (moments, step counts) as a torch archive
//   state/NAME            U8 or any dtype: RNG states (state/torch_default, state/generator_X)
//   __metadata__          format, completed steps, elapsed seconds, EMA update counts
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "models/train_resume.h"
#include "models/trainer.h"

namespace xmogen {

namespace {

constexpr const char* kCheckpointFormat = "xmogen-train-checkpoint-1";

torch::Tensor bytesTensor(const std::string& bytes) {
  torch::Tensor t = torch::empty({int64_t(bytes.size())}, torch::kUInt8);
  if (!bytes.empty()) std::memcpy(t.data_ptr(), bytes.data(), bytes.size());
  return t;
}

std::string tensorBytes(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous();
  return std::string(static_cast<const char*>(c.data_ptr()), c.nbytes());
}

// Entries under PREFIX/ with the prefix removed.
TensorMap withPrefix(const TensorMap& all, const std::string& prefix) {
  TensorMap out;
  for (const auto& [name, t] : all)
    if (name.compare(0, prefix.size(), prefix) == 0) out[name.substr(prefix.size())] = t;
  return out;
}

}  // namespace

void TrainLoop::saveCheckpoint(int completed_steps, double elapsed_s) {
  TensorMap all;
  std::map<std::string, std::string> meta{{"format", kCheckpointFormat},
                                          {"step", std::to_string(completed_steps)},
                                          {"elapsed_s", std::to_string(elapsed_s)},
                                          {"total_steps", std::to_string(options_.total_steps)}};
  for (const auto& [key, value] : options_.identity) meta["run/" + key] = value;
  for (const auto& [name, module] : modules_) {
    for (const auto& [t, v] : moduleTensors(*module)) all["model/" + name + "/" + t] = v;
    const auto e = emas_.find(name);
    if (e != emas_.end()) {
      for (const auto& [t, v] : e->second->tensors()) all["ema/" + name + "/" + t] = v;
      meta["ema_updates/" + name] = std::to_string(e->second->updates());
    }
  }
  std::ostringstream optim;
  torch::serialize::OutputArchive archive;
  optimizer_->save(archive);
  archive.save_to(optim);
  all["optimizer"] = bytesTensor(optim.str());
  for (const NamedState& s : states_) all["state/" + s.name] = s.save();
  saveTensors(checkpointPath(), all, meta);
}

int TrainLoop::loadCheckpoint(double* elapsed_s) {
  const std::filesystem::path path = checkpointPath();
  const std::string where = path.string();
  if (!std::filesystem::exists(path))
    throw std::runtime_error(where + ": no checkpoint to resume from (run without --resume)");
  const SafetensorsFile file = SafetensorsFile::read(path);
  const auto& meta = file.metadata();
  auto field = [&](const std::string& key) -> const std::string& {
    const auto it = meta.find(key);
    if (it == meta.end()) throw std::runtime_error(where + ": metadata '" + key + "' is missing");
    return it->second;
  };
  if (field("format") != kCheckpointFormat)
    throw std::runtime_error(where + ": format '" + field("format") + "', expected '" +
                             kCheckpointFormat + "'");
  checkResumeMetadata(meta, options_.total_steps, options_.identity, where);
  const int64_t step = checkpointInteger(meta, "step", where);
  *elapsed_s = checkpointNumber(meta, "elapsed_s", where);
  const TensorMap all = tensorsFromSafetensors(file);

  for (const auto& [name, module] : modules_) {
    loadModuleTensors(*module, withPrefix(all, "model/" + name + "/"),
                      where + " (module " + name + ")");
    const auto e = emas_.find(name);
    if (e != emas_.end())
      e->second->load(withPrefix(all, "ema/" + name + "/"),
                      checkpointInteger(meta, "ema_updates/" + name, where), where);
  }
  const auto optim = all.find("optimizer");
  if (optim == all.end()) throw std::runtime_error(where + ": tensor 'optimizer' is missing");
  const std::string bytes = tensorBytes(optim->second);
  torch::serialize::InputArchive archive;
  archive.load_from(bytes.data(), bytes.size());
  optimizer_->load(archive);
  for (const NamedState& s : states_) {
    const auto it = all.find("state/" + s.name);
    if (it == all.end())
      throw std::runtime_error(where + ": tensor 'state/" + s.name +
                               "' is missing (a generator registered now was not saved)");
    s.load(it->second);
  }
  return step;
}

}  // namespace xmogen
