#include "core/npy.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "core/atomic_file.h"

namespace xmogen {

namespace {

constexpr char kMagic[] = "\x93NUMPY";

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw std::runtime_error(path.string() + ": " + what);
}

// Value of `key` in the header dict, as the raw text up to the next top-level comma or brace.
std::string headerValue(const std::string& header, const std::string& key,
                        const std::filesystem::path& path) {
  const std::string quoted1 = "'" + key + "'", quoted2 = "\"" + key + "\"";
  size_t at = header.find(quoted1);
  if (at == std::string::npos) at = header.find(quoted2);
  if (at == std::string::npos) fail(path, "npy header has no '" + key + "' entry");
  size_t colon = header.find(':', at);
  if (colon == std::string::npos) fail(path, "npy header entry '" + key + "' has no value");
  size_t start = header.find_first_not_of(' ', colon + 1);
  int depth = 0;
  size_t end = start;
  for (; end < header.size(); ++end) {
    const char c = header[end];
    if (c == '(' || c == '[') ++depth;
    if (c == ')' || c == ']') --depth;
    if (depth == 0 && (c == ',' || c == '}')) break;
  }
  std::string v = header.substr(start, end - start);
  while (!v.empty() && v.back() == ' ') v.pop_back();
  return v;
}

std::vector<int64_t> parseShape(const std::string& v, const std::filesystem::path& path) {
  if (v.size() < 2 || v.front() != '(' || v.back() != ')')
    fail(path, "npy shape '" + v + "' is not a tuple");
  std::vector<int64_t> shape;
  std::string num;
  for (size_t i = 1; i + 1 <= v.size(); ++i) {
    const char c = i + 1 < v.size() ? v[i] : ',';
    if (c >= '0' && c <= '9') {
      num += c;
    } else if (c == ',') {
      // 18 digits fit an int64; a longer dimension cannot be a real array's.
      if (num.size() > 18) fail(path, "npy shape '" + v + "' has a dimension too large to read");
      if (!num.empty()) shape.push_back(std::stoll(num));
      num.clear();
    } else if (c != ' ' && c != 'L') {
      fail(path, "npy shape '" + v + "' has an unexpected character");
    }
  }
  return shape;
}

// "(t, j, k)": the C-order index of flat element `i` in `shape`, as numpy prints it.
std::string indexText(const std::vector<int64_t>& shape, size_t i) {
  std::vector<int64_t> index(shape.size());
  for (size_t d = shape.size(); d-- > 0;) {
    index[d] = static_cast<int64_t>(i % static_cast<size_t>(shape[d]));
    i /= static_cast<size_t>(shape[d]);
  }
  std::string out = "(";
  for (size_t d = 0; d < index.size(); ++d) out += (d ? ", " : "") + std::to_string(index[d]);
  return out + (index.size() == 1 ? ",)" : ")");
}

std::string formatValue(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

int64_t NpyArray::size() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

NpyArray readNpy(const std::filesystem::path& path) {
  const std::string bytes = readFile(path);
  if (bytes.size() < 10 || bytes.compare(0, 6, kMagic, 6) != 0)
    fail(path, "not a .npy file (missing \\x93NUMPY magic)");
  const int major = static_cast<unsigned char>(bytes[6]);
  size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) fail(path, "truncated npy header");
    for (int i = 0; i < 4; ++i)
      header_len |= static_cast<size_t>(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
    header_start = 12;
  } else {
    fail(path, "unsupported npy format version " + std::to_string(major));
  }
  if (bytes.size() < header_start + header_len) fail(path, "truncated npy header");
  const std::string header = bytes.substr(header_start, header_len);

  const std::string descr = headerValue(header, "descr", path);
  NpyArray out;
  size_t item = 0;
  if (descr == "'<f4'" || descr == "\"<f4\"") {
    item = 4;
  } else if (descr == "'<f8'" || descr == "\"<f8\"") {
    item = 8;
    out.was_float64 = true;
  } else {
    fail(path, "dtype " + descr +
                   " is not supported (expected little-endian float32 '<f4' or "
                   "float64 '<f8')");
  }
  if (headerValue(header, "fortran_order", path) != "False")
    fail(path, "Fortran-ordered arrays are not supported (expected C order)");
  out.shape = parseShape(headerValue(header, "shape", path), path);
  for (int64_t d : out.shape)
    if (d < 0) fail(path, "negative dimension in npy shape");
  // The byte count is multiplied out with an overflow check: a shape whose product wraps around
  // could otherwise match the data's size and be read past its end.
  const size_t data_start = header_start + header_len;
  uint64_t count64 = 1;
  for (int64_t d : out.shape) {
    if (d != 0 && count64 > std::numeric_limits<uint64_t>::max() / item / uint64_t(d))
      fail(path, "npy shape " + headerValue(header, "shape", path) +
                     " is too large: its byte count overflows");
    count64 *= uint64_t(d);
  }
  const size_t count = static_cast<size_t>(count64);
  const size_t expected = count * item;
  if (bytes.size() - data_start < expected)
    fail(path, "truncated data: " + std::to_string(bytes.size() - data_start) + " bytes for " +
                   std::to_string(count) + " values of " + std::to_string(item) +
                   " bytes (expected " + std::to_string(expected) + ")");
  if (bytes.size() - data_start > expected)
    fail(path, "trailing bytes after the array data (" +
                   std::to_string(bytes.size() - data_start - expected) + " extra)");
  out.data.resize(count);
  const char* p = bytes.data() + data_start;
  // x86-64 and aarch64 are little endian, as the files are; memcpy avoids unaligned reads.
  for (size_t i = 0; i < count; ++i) {
    if (item == 4) {
      float f;
      std::memcpy(&f, p + i * 4, 4);
      out.data[i] = f;
    } else {
      double d;
      std::memcpy(&d, p + i * 8, 8);
      // Every array of ours is used as float32; a finite double beyond its range would turn
      // into inf (or NaN further on) once narrowed, so it is refused here, where it can be named.
      // NaN and inf stay for the callers, which say what the value was meant to be.
      if (std::isfinite(d) && std::abs(d) > std::numeric_limits<float>::max())
        fail(path, "value " + formatValue(d) + " at index " + indexText(out.shape, i) +
                       " (element " + std::to_string(i) +
                       ") is outside the float32 range (|v| <= 3.4e38)");
      out.data[i] = d;
    }
  }
  return out;
}

std::string encodeNpy(const std::vector<int64_t>& shape, const void* data, bool float64) {
  std::string dims;
  int64_t count = 1;
  for (int64_t d : shape) {
    dims += std::to_string(d) + ", ";
    count *= d;
  }
  // Python tuple syntax: "(3, 4)", but "(3,)" for one dimension and "()" for a scalar.
  if (shape.size() == 1) dims.pop_back();
  if (shape.size() > 1) dims.erase(dims.size() - 2);
  std::string header = std::string("{'descr': '") + (float64 ? "<f8" : "<f4") +
                       "', 'fortran_order': False, 'shape': (" + dims + "), }";
  // Pad with spaces so that magic + length + header + '\n' is a multiple of 64 (numpy's layout).
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::string out(kMagic, 6);
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>((header.size() >> 8) & 0xff);
  out += header;
  out.append(static_cast<const char*>(data), static_cast<size_t>(count) * (float64 ? 8 : 4));
  return out;
}

void writeNpyFloat32(const std::filesystem::path& path, const std::vector<int64_t>& shape,
                     const float* data) {
  writeFileAtomically(path, encodeNpy(shape, data, false));
}

void writeNpyFloat64(const std::filesystem::path& path, const std::vector<int64_t>& shape,
                     const double* data) {
  writeFileAtomically(path, encodeNpy(shape, data, true));
}

}  // namespace xmogen
