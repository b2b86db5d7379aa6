// NumPy .npy files (format 1.0-3.0): float32 and float64 arrays in C order, little endian.
// Anything else (other dtypes, Fortran order, big endian, truncated data) is refused with a
// message naming the file and the problem, so datasets stay readable with plain numpy.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace xmogen {

struct NpyArray {
  std::vector<int64_t> shape;
  std::vector<double> data;  // values in C order, widened to double whatever the file's dtype
  bool was_float64 = false;  // dtype on disk

  int64_t size() const;
};

// Throws std::runtime_error "<path>: <problem>" on any format violation, and for a float64 value
// beyond float32 range (every array of ours is used as float32), naming its index. NaN and inf
// are returned as they are: callers say what their values must be.
NpyArray readNpy(const std::filesystem::path& path);

// Writes float32 ('<f4') atomically. data.size() must equal the product of shape.
void writeNpyFloat32(const std::filesystem::path& path, const std::vector<int64_t>& shape,
                     const float* data);
// Writes float64 ('<f8') atomically.
void writeNpyFloat64(const std::filesystem::path& path, const std::vector<int64_t>& shape,
                     const double* data);

// Serialises to bytes without writing (used by tests and by the atomic writers above).
std::string encodeNpy(const std::vector<int64_t>& shape, const void* data, bool float64);

}  // namespace xmogen
