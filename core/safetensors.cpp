#include "core/safetensors.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"

namespace xmogen {

namespace {

using nlohmann::json;

// Headers of real checkpoints are a few hundred kB; a huge N means a corrupt or hostile file, and
// refusing it early avoids allocating gigabytes for the JSON parser (the reference reader has
// the same limit).
constexpr uint64_t kMaxHeaderBytes = 100'000'000;

bool hostIsLittleEndian() {
  const uint16_t probe = 1;
  uint8_t first;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

// The format is little-endian; on a big-endian host every element is byte-reversed both ways.
void swapToFromLittleEndian(std::string& bytes, size_t element_size) {
  if (hostIsLittleEndian() || element_size == 1) return;
  for (size_t at = 0; at + element_size <= bytes.size(); at += element_size)
    std::reverse(bytes.begin() + at, bytes.begin() + at + element_size);
}

bool parseDtype(const std::string& s, SafeDtype* out) {
  static const std::pair<const char*, SafeDtype> kNames[] = {
      {"F32", SafeDtype::F32}, {"F64", SafeDtype::F64}, {"I64", SafeDtype::I64},
      {"I32", SafeDtype::I32}, {"U8", SafeDtype::U8},   {"BOOL", SafeDtype::BOOL}};
  for (const auto& [name, dtype] : kNames)
    if (s == name) {
      *out = dtype;
      return true;
    }
  return false;
}

// Element count with overflow checks: a shape of [2^40, 2^40] must not wrap to a small size.
bool checkedNumel(const std::vector<int64_t>& shape, uint64_t element_size, uint64_t* bytes) {
  uint64_t n = element_size;
  for (int64_t d : shape) {
    if (d < 0) return false;
    if (d != 0 && n > std::numeric_limits<uint64_t>::max() / uint64_t(d)) return false;
    n *= uint64_t(d);
  }
  *bytes = n;
  return true;
}

std::string shapeText(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

}  // namespace

const char* safeDtypeName(SafeDtype dtype) {
  switch (dtype) {
    case SafeDtype::F32:
      return "F32";
    case SafeDtype::F64:
      return "F64";
    case SafeDtype::I64:
      return "I64";
    case SafeDtype::I32:
      return "I32";
    case SafeDtype::U8:
      return "U8";
    case SafeDtype::BOOL:
      return "BOOL";
  }
  return "?";
}

size_t safeDtypeSize(SafeDtype dtype) {
  switch (dtype) {
    case SafeDtype::F64:
    case SafeDtype::I64:
      return 8;
    case SafeDtype::F32:
    case SafeDtype::I32:
      return 4;
    case SafeDtype::U8:
    case SafeDtype::BOOL:
      return 1;
  }
  return 0;
}

int64_t SafeTensorInfo::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

std::string encodeSafetensors(const std::map<std::string, SafeTensorIn>& tensors,
                              const std::map<std::string, std::string>& metadata) {
  json header = json::object();
  if (!metadata.empty()) header["__metadata__"] = metadata;
  uint64_t offset = 0;
  for (const auto& [name, t] : tensors) {
    if (name == "__metadata__")
      throw std::invalid_argument("safetensors: the tensor name __metadata__ is reserved");
    uint64_t expected = 0;
    if (!checkedNumel(t.shape, safeDtypeSize(t.dtype), &expected) || expected != t.data.size())
      throw std::invalid_argument("safetensors: tensor '" + name + "': shape " +
                                  shapeText(t.shape) + " of " + safeDtypeName(t.dtype) + " needs " +
                                  std::to_string(expected) + " bytes, got " +
                                  std::to_string(t.data.size()));
    header[name] = {{"dtype", safeDtypeName(t.dtype)},
                    {"shape", t.shape},
                    {"data_offsets", {offset, offset + t.data.size()}}};
    offset += t.data.size();
  }
  std::string text = header.dump();
  // Pad so the data starts 8-byte aligned (the 8 length bytes + header); readers may then map
  // the file and view F64/I64 tensors in place.
  while ((8 + text.size()) % 8 != 0) text += ' ';
  std::string out;
  out.reserve(8 + text.size() + offset);
  const uint64_t n = text.size();
  for (int i = 0; i < 8; ++i) out += char((n >> (8 * i)) & 0xff);
  out += text;
  for (const auto& [name, t] : tensors) {
    std::string le(t.data);
    swapToFromLittleEndian(le, safeDtypeSize(t.dtype));
    out += le;
  }
  return out;
}

SafetensorsFile SafetensorsFile::read(const std::filesystem::path& path) {
  return parse(readFile(path), path.string());
}

SafetensorsFile SafetensorsFile::parse(std::string bytes, const std::string& where) {
  auto fail = [&](const std::string& what) { throw std::runtime_error(where + ": " + what); };
  if (bytes.size() < 8)
    fail("not a safetensors file: " + std::to_string(bytes.size()) +
         " bytes, the 8-byte header length is missing");
  uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= uint64_t(uint8_t(bytes[i])) << (8 * i);
  if (n > kMaxHeaderBytes || n > bytes.size() - 8)
    fail("header length " + std::to_string(n) + " does not fit in a file of " +
         std::to_string(bytes.size()) + " bytes");
  json header;
  try {
    header = json::parse(bytes.begin() + 8, bytes.begin() + 8 + long(n));
  } catch (const json::exception& e) {
    fail(std::string("header is not valid JSON: ") + e.what());
  }
  if (!header.is_object()) fail("header is not a JSON object");

  SafetensorsFile file;
  file.where_ = where;
  file.data_start_ = 8 + n;
  const uint64_t data_size = bytes.size() - file.data_start_;
  for (const auto& [name, entry] : header.items()) {
    if (name == "__metadata__") {
      if (!entry.is_object()) fail("__metadata__ is not an object");
      for (const auto& [k, v] : entry.items()) {
        if (!v.is_string()) fail("__metadata__." + k + ": expected a string");
        file.metadata_[k] = v.get<std::string>();
      }
      continue;
    }
    const std::string at = "tensor '" + name + "': ";
    if (!entry.is_object()) fail(at + "expected an object");
    SafeTensorInfo info;
    if (!entry.contains("dtype") || !entry["dtype"].is_string() ||
        !parseDtype(entry["dtype"].get<std::string>(), &info.dtype))
      fail(at + "dtype " + (entry.contains("dtype") ? entry["dtype"].dump() : "missing") +
           " is not one of F32, F64, I64, I32, U8, BOOL");
    if (!entry.contains("shape") || !entry["shape"].is_array())
      fail(at + "shape: expected an array of integers");
    for (const json& d : entry["shape"]) {
      if (!d.is_number_integer() || d.get<int64_t>() < 0)
        fail(at + "shape: expected non-negative integers, got " + entry["shape"].dump());
      info.shape.push_back(d.get<int64_t>());
    }
    const json& off = entry.contains("data_offsets") ? entry["data_offsets"] : json();
    if (!off.is_array() || off.size() != 2 || !off[0].is_number_unsigned() ||
        !off[1].is_number_unsigned())
      fail(at + "data_offsets: expected [begin, end] as two non-negative integers");
    info.begin = off[0].get<uint64_t>();
    info.end = off[1].get<uint64_t>();
    if (info.end < info.begin)
      fail(at + "data_offsets [" + std::to_string(info.begin) + ", " + std::to_string(info.end) +
           "] end before begin");
    if (info.end > data_size)
      fail(at + "data_offsets end " + std::to_string(info.end) + " is past the data (" +
           std::to_string(data_size) + " bytes): file truncated?");
    uint64_t expected = 0;
    if (!checkedNumel(info.shape, safeDtypeSize(info.dtype), &expected) ||
        expected != info.end - info.begin)
      fail(at + "shape " + shapeText(info.shape) + " of " + safeDtypeName(info.dtype) + " needs " +
           std::to_string(expected) + " bytes, data_offsets give " +
           std::to_string(info.end - info.begin));
    file.tensors_[name] = std::move(info);
  }

  // Sorted by offset, each tensor must start where the previous one ended: this refuses overlap
  // (two names sharing bytes), holes and trailing bytes alike.
  std::vector<std::pair<const std::string*, const SafeTensorInfo*>> order;
  for (const auto& [name, info] : file.tensors_) order.push_back({&name, &info});
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    return a.second->begin != b.second->begin ? a.second->begin < b.second->begin
                                              : a.second->end < b.second->end;
  });
  uint64_t covered = 0;
  const std::string* previous = nullptr;
  for (const auto& [name, info] : order) {
    if (info->begin < covered)
      fail("tensor '" + *name + "' overlaps tensor '" + *previous + "' (bytes " +
           std::to_string(info->begin) + " < " + std::to_string(covered) + ")");
    if (info->begin > covered)
      fail("tensor '" + *name + "' starts at " + std::to_string(info->begin) +
           ", leaving a hole after byte " + std::to_string(covered));
    covered = info->end;
    previous = name;
  }
  if (covered != data_size)
    fail(std::to_string(data_size - covered) + " trailing bytes after the last tensor");
  file.bytes_ = std::move(bytes);
  return file;
}

const SafeTensorInfo& SafetensorsFile::info(const std::string& name) const {
  const auto it = tensors_.find(name);
  if (it == tensors_.end()) throw std::runtime_error(where_ + ": no tensor '" + name + "'");
  return it->second;
}

std::string SafetensorsFile::hostBytes(const std::string& name) const {
  const SafeTensorInfo& t = info(name);
  std::string out = bytes_.substr(data_start_ + t.begin, t.end - t.begin);
  swapToFromLittleEndian(out, safeDtypeSize(t.dtype));
  return out;
}

}  // namespace xmogen
