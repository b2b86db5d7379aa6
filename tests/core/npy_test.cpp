#include "core/npy.h"

#include <cmath>
#include <filesystem>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/clip_io.h"
#include "test_paths.h"

using namespace xmogen;

namespace {

// Per process: CTest runs the cases in parallel, and two of them write bad.npy.
std::filesystem::path tmp(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("xmogen_npy_test_" + std::to_string(long(::getpid())) + "_" + name);
}

std::string readError(const std::string& bytes) {
  const auto p = tmp("bad.npy");
  writeFileAtomically(p, bytes);
  try {
    readNpy(p);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("npy float32 and float64 round-trip with shape", "[npy]") {
  std::vector<float> f(2 * 3 * 4);
  for (size_t i = 0; i < f.size(); ++i) f[i] = 0.25f * i - 1.5f;
  writeNpyFloat32(tmp("f32.npy"), {2, 3, 4}, f.data());
  const NpyArray a = readNpy(tmp("f32.npy"));
  CHECK(a.shape == std::vector<int64_t>{2, 3, 4});
  CHECK_FALSE(a.was_float64);
  for (size_t i = 0; i < f.size(); ++i) CHECK(a.data[i] == f[i]);

  std::vector<double> d{1e-300, -2.5, 3.141592653589793};
  writeNpyFloat64(tmp("f64.npy"), {3}, d.data());
  const NpyArray b = readNpy(tmp("f64.npy"));
  CHECK(b.shape == std::vector<int64_t>{3});
  CHECK(b.was_float64);
  CHECK(b.data == d);
  // numpy's layout: the data starts at a multiple of 64 bytes, header ends with '\n'.
  const std::string bytes = encodeNpy({3}, d.data(), true);
  const size_t data_start = bytes.size() - 3 * 8;
  CHECK(data_start % 64 == 0);
  CHECK(bytes[data_start - 1] == '\n');
  CHECK(bytes.find("'shape': (3,)") != std::string::npos);
}

TEST_CASE("npy reads the real HumanML3D clip and MoMask's float64 vectors", "[npy][realdata]") {
  const auto joints = test::sharedPath("realdata/human/humanml3d/new_joints/012314.npy");
  if (!joints.empty()) {
    const NpyArray a = readNpy(joints);
    CHECK(a.shape == std::vector<int64_t>{170, 22, 3});
    CHECK_FALSE(a.was_float64);
  }
  const auto vecs = test::sharedPath("realdata/human/humanml3d/momask_example_000612_vecs.npy");
  if (!vecs.empty()) {
    const NpyArray b = readNpy(vecs);
    CHECK(b.shape == std::vector<int64_t>{199, 263});
    CHECK(b.was_float64);
  }
}

TEST_CASE("npy refuses other dtypes, Fortran order, big endian and truncation", "[npy]") {
  std::vector<float> f(6, 1.0f);
  const std::string good = encodeNpy({2, 3}, f.data(), false);
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  CHECK_THAT(readError(replaced("<f4", "<i4")),
             Catch::Contains("bad.npy") && Catch::Contains("dtype '<i4'"));
  CHECK_THAT(readError(replaced("<f4", ">f4")), Catch::Contains("dtype '>f4'"));
  CHECK_THAT(readError(replaced("False", "True ")), Catch::Contains("Fortran"));
  CHECK_THAT(readError(good.substr(0, good.size() - 5)),
             Catch::Contains("truncated data") && Catch::Contains("expected 24"));
  CHECK_THAT(readError(good.substr(0, 20)), Catch::Contains("truncated npy header"));
  CHECK_THAT(readError("hello world, not numpy"), Catch::Contains("magic"));
  CHECK_THAT(readError(good + "xx"), Catch::Contains("trailing bytes"));
  CHECK_THROWS_WITH(readNpy(tmp("does_not_exist.npy")), Catch::Contains("cannot open"));
}

TEST_CASE("npy refuses a shape whose byte count overflows, even when it wraps to the data's size",
          "[npy]") {
  std::vector<float> f(6, 1.0f);
  std::string bytes = encodeNpy({2, 3}, f.data(), false);
  // 922337203685477582 x 5 x 4 bytes is 2^64 + 24: it wraps to the 24 bytes the file holds.
  const std::string big = "(922337203685477582, 5)";
  const size_t at = bytes.find("(2, 3)");
  bytes.replace(at, 6, big);
  const size_t pad = bytes.find("   \n");  // the header's padding keeps its length
  REQUIRE(pad != std::string::npos);
  bytes.erase(pad, big.size() - 6);
  CHECK_THAT(readError(bytes), Catch::Contains("bad.npy") && Catch::Contains("too large"));
  std::string digits = encodeNpy({2, 3}, f.data(), false);
  digits.replace(digits.find("(2, 3)"), 6, "(123456789012345678901, 3)");
  digits.erase(digits.find("   \n"), 20);
  CHECK_THAT(readError(digits), Catch::Contains("too large"));
}

TEST_CASE("npy refuses float64 values beyond float32 range, naming their index", "[npy]") {
  // Every array of ours is used as float32: a float64 1e300 passed the finite checks as a double
  // and became inf (or -nan in a converted BVH) once narrowed.
  std::vector<double> d(2 * 25 * 3, 0.5);
  d[(1 * 25 + 4) * 3 + 2] = -1e300;
  const std::string bytes = encodeNpy({2, 25, 3}, d.data(), true);
  CHECK_THAT(readError(bytes), Catch::Contains("bad.npy") && Catch::Contains("(1, 4, 2)") &&
                                   Catch::Contains("element 89") && Catch::Contains("float32"));
  // The largest float32 magnitude is kept; NaN is left to the callers, which name what it is.
  d[(1 * 25 + 4) * 3 + 2] = 3.4e38;
  d[0] = std::nan("");
  writeFileAtomically(tmp("edge.npy"), encodeNpy({2, 25, 3}, d.data(), true));
  const NpyArray a = readNpy(tmp("edge.npy"));
  CHECK(a.data[89] == 3.4e38);
  CHECK_THROWS_WITH(clipFromNpy(a, "edge.npy"),
                    Catch::Contains("edge.npy: frame 0 joint 0 is not finite"));
}

TEST_CASE("clip npy: a value that is not finite once stored as float32 is refused", "[npy]") {
  // clipFromNpy takes arrays that never went through readNpy too (tests, tools).
  NpyArray a;
  a.shape = {2, 22, 3};
  a.data.assign(2 * 22 * 3, 0.25);
  a.data[(1 * 22 + 7) * 3] = 1e300;
  a.was_float64 = true;
  CHECK_THROWS_WITH(clipFromNpy(a, "mem.npy"),
                    Catch::Contains("mem.npy: frame 1 joint 7 is not finite"));
  a.data[(1 * 22 + 7) * 3] = 1e30;
  CHECK(clipFromNpy(a, "mem.npy").joint(1, 7).x == Approx(1e30));
}
