#include "models/tensor_file.h"

#include <cstring>
#include <set>
#include <stdexcept>
#include <vector>

#include "core/atomic_file.h"

namespace xmogen {

namespace {

SafeDtype toSafeDtype(torch::ScalarType t, const std::string& name) {
  switch (t) {
    case torch::kFloat32:
      return SafeDtype::F32;
    case torch::kFloat64:
      return SafeDtype::F64;
    case torch::kInt64:
      return SafeDtype::I64;
    case torch::kInt32:
      return SafeDtype::I32;
    case torch::kUInt8:
      return SafeDtype::U8;
    case torch::kBool:
      return SafeDtype::BOOL;
    default:
      throw std::invalid_argument("tensor '" + name + "': dtype " + std::string(c10::toString(t)) +
                                  " cannot be stored (float32, float64, int64, int32, uint8, "
                                  "bool are)");
  }
}

torch::ScalarType toTorchDtype(SafeDtype t) {
  switch (t) {
    case SafeDtype::F32:
      return torch::kFloat32;
    case SafeDtype::F64:
      return torch::kFloat64;
    case SafeDtype::I64:
      return torch::kInt64;
    case SafeDtype::I32:
      return torch::kInt32;
    case SafeDtype::U8:
      return torch::kUInt8;
    case SafeDtype::BOOL:
      return torch::kBool;
  }
  return torch::kFloat32;
}

}  // namespace

std::string shapeString(c10::IntArrayRef shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

std::string encodeTensors(const TensorMap& tensors,
                          const std::map<std::string, std::string>& metadata) {
  // The contiguous CPU copies must outlive encodeSafetensors, which only views their bytes.
  std::vector<torch::Tensor> keep;
  std::map<std::string, SafeTensorIn> in;
  for (const auto& [name, tensor] : tensors) {
    if (!tensor.defined()) throw std::invalid_argument("tensor '" + name + "' is undefined");
    torch::Tensor t = tensor.detach().to(torch::kCPU).contiguous();
    keep.push_back(t);
    SafeTensorIn s;
    s.dtype = toSafeDtype(t.scalar_type(), name);
    s.shape.assign(t.sizes().begin(), t.sizes().end());
    s.data = std::string_view(static_cast<const char*>(t.data_ptr()), t.nbytes());
    in[name] = s;
  }
  return encodeSafetensors(in, metadata);
}

void saveTensors(const std::filesystem::path& path, const TensorMap& tensors,
                 const std::map<std::string, std::string>& metadata) {
  writeFileAtomically(path, encodeTensors(tensors, metadata));
}

TensorMap tensorsFromSafetensors(const SafetensorsFile& file) {
  TensorMap out;
  for (const auto& [name, info] : file.tensors()) {
    torch::Tensor t =
        torch::empty(info.shape, torch::TensorOptions().dtype(toTorchDtype(info.dtype)));
    const std::string bytes = file.hostBytes(name);
    if (bytes.size() != t.nbytes())
      throw std::runtime_error(file.where() + ": tensor '" + name + "': size mismatch");
    if (!bytes.empty()) std::memcpy(t.data_ptr(), bytes.data(), bytes.size());
    out[name] = t;
  }
  return out;
}

TensorMap loadTensors(const std::filesystem::path& path) {
  return tensorsFromSafetensors(SafetensorsFile::read(path));
}

TensorMap moduleTensors(const torch::nn::Module& module) {
  TensorMap out;
  for (const auto& p : module.named_parameters(/*recurse=*/true)) out[p.key()] = p.value().detach();
  for (const auto& b : module.named_buffers(/*recurse=*/true)) out[b.key()] = b.value().detach();
  return out;
}

void loadModuleTensors(torch::nn::Module& module, const TensorMap& tensors,
                       const std::string& where) {
  std::vector<std::pair<torch::Tensor, torch::Tensor>> copies;  // (destination, source)
  auto check = [&](const std::string& name, const torch::Tensor& dst) {
    const auto it = tensors.find(name);
    if (it == tensors.end())
      throw std::runtime_error(where + ": tensor '" + name + "' is missing (the model expects " +
                               shapeString(dst.sizes()) + ")");
    if (it->second.sizes() != dst.sizes())
      throw std::runtime_error(where + ": tensor '" + name + "' has shape " +
                               shapeString(it->second.sizes()) + ", the model expects " +
                               shapeString(dst.sizes()));
    copies.push_back({dst, it->second});
  };
  std::set<std::string> known;
  for (const auto& p : module.named_parameters(true)) {
    check(p.key(), p.value());
    known.insert(p.key());
  }
  for (const auto& b : module.named_buffers(true)) {
    check(b.key(), b.value());
    known.insert(b.key());
  }
  for (const auto& [name, t] : tensors)
    if (!known.count(name))
      throw std::runtime_error(where + ": tensor '" + name + "' " + shapeString(t.sizes()) +
                               " is not part of the model (another model or config?)");
  torch::NoGradGuard no_grad;
  for (auto& [dst, src] : copies) dst.copy_(src);
}

void saveModule(const std::filesystem::path& path, const torch::nn::Module& module) {
  saveTensors(path, moduleTensors(module));
}

void loadModule(const std::filesystem::path& path, torch::nn::Module& module) {
  loadModuleTensors(module, loadTensors(path), path.string());
}

}  // namespace xmogen
