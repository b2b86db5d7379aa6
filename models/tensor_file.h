// torch::Tensor <-> safetensors (core/safetensors.h): named maps of tensors, and a module's
// parameters + buffers. Used by bundles (models/bundle.h) and training checkpoints.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include <torch/torch.h>

#include "core/safetensors.h"

namespace xmogen {

using TensorMap = std::map<std::string, torch::Tensor>;

// Encodes CPU copies of the tensors (made contiguous). Supported dtypes: float32, float64,
// int64, int32, uint8, bool; any other dtype is refused naming the tensor.
std::string encodeTensors(const TensorMap& tensors,
                          const std::map<std::string, std::string>& metadata = {});
// Writes atomically (core/atomic_file.h).
void saveTensors(const std::filesystem::path& path, const TensorMap& tensors,
                 const std::map<std::string, std::string>& metadata = {});

// Every tensor of a parsed file, as owning CPU tensors.
TensorMap tensorsFromSafetensors(const SafetensorsFile& file);
TensorMap loadTensors(const std::filesystem::path& path);

// named_parameters() + named_buffers() (recursively, with dotted names), detached. Parameter
// and buffer names never collide inside one module tree, so one map holds both.
TensorMap moduleTensors(const torch::nn::Module& module);

// Copies `tensors` into the module's parameters and buffers, in place and without autograd.
// Refuses, naming `where` (the file) and the tensor: a tensor the module has that is missing, a
// shape that differs (both shapes given), and a tensor the module does not have. Nothing is
// copied unless every check passes, so a refused load leaves the module untouched.
void loadModuleTensors(torch::nn::Module& module, const TensorMap& tensors,
                       const std::string& where);

// A module <-> one safetensors file (its parameters and buffers; the load checks as above).
void saveModule(const std::filesystem::path& path, const torch::nn::Module& module);
void loadModule(const std::filesystem::path& path, torch::nn::Module& module);

std::string shapeString(c10::IntArrayRef shape);  // "[2, 3]"

}  // namespace xmogen
