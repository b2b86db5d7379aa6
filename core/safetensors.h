// The safetensors format (https://github.com/huggingface/safetensors), read and written here with
// no dependency beyond nlohmann::json, so that bundles open in numpy/PyTorch tools unchanged:
//
//   u64 little-endian N | N bytes of JSON header | data bytes
//
// The header maps each tensor name to {"dtype", "shape", "data_offsets": [begin, end)} with the
// offsets relative to the start of the data bytes; an optional "__metadata__" object maps
// strings to strings. Tensors are little-endian and row-major.
//
// Validity rules (parseSafetensors refuses anything else, naming the file and the tensor):
//  1. the file holds at least 8 bytes and N fits in the rest of the file (and is < 100 MB);
//  2. the header is a JSON object; every entry but __metadata__ has a known dtype, a shape of
//     non-negative integers and two ordered offsets;
//  3. end - begin equals the element count times the dtype's size, and end is inside the data;
//  4. no two tensors overlap, and the tensors cover the data bytes with no hole or trailing byte.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace xmogen {

enum class SafeDtype { F32, F64, I64, I32, U8, BOOL };

const char* safeDtypeName(SafeDtype dtype);  // "F32", ...
size_t safeDtypeSize(SafeDtype dtype);       // bytes per element

// One tensor to write: `data` holds the elements in host order (non-owning; it must outlive
// encodeSafetensors). Element count of `shape` times the dtype size must equal data.size().
struct SafeTensorIn {
  SafeDtype dtype = SafeDtype::F32;
  std::vector<int64_t> shape;
  std::string_view data;
};

// One tensor read back: shape, dtype and where its bytes sit inside SafetensorsFile::bytes().
struct SafeTensorInfo {
  SafeDtype dtype = SafeDtype::F32;
  std::vector<int64_t> shape;
  uint64_t begin = 0, end = 0;  // relative to the data section
  int64_t numel() const;
};

// Encodes tensors (written in name order) with the header padded by spaces to a multiple of 8
// bytes so that every tensor starts 8-byte aligned. Throws std::invalid_argument naming the tensor
// when a size does not match its shape.
std::string encodeSafetensors(const std::map<std::string, SafeTensorIn>& tensors,
                              const std::map<std::string, std::string>& metadata = {});

class SafetensorsFile {
 public:
  // Validates everything listed above; `where` (usually the path) starts every error message.
  static SafetensorsFile parse(std::string bytes, const std::string& where);
  static SafetensorsFile read(const std::filesystem::path& path);

  const std::map<std::string, SafeTensorInfo>& tensors() const { return tensors_; }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }
  bool has(const std::string& name) const { return tensors_.count(name) > 0; }
  // Throws naming the file and the tensor when absent.
  const SafeTensorInfo& info(const std::string& name) const;
  // The tensor's little-endian bytes, converted to host order (a copy).
  std::string hostBytes(const std::string& name) const;
  const std::string& where() const { return where_; }

 private:
  std::string where_;
  std::string bytes_;
  uint64_t data_start_ = 0;
  std::map<std::string, SafeTensorInfo> tensors_;
  std::map<std::string, std::string> metadata_;
};

}  // namespace xmogen
