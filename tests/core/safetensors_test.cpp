#include "core/safetensors.h"

#include <cstring>
#include <filesystem>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"

using namespace xmogen;

namespace {

std::string_view view(const void* p, size_t n) { return {static_cast<const char*>(p), n}; }

// A file with one hand-written header: lets the tests build exactly the broken files they need.
std::string rawFile(const std::string& header, size_t data_bytes) {
  std::string out;
  const uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) out += char((n >> (8 * i)) & 0xff);
  return out + header + std::string(data_bytes, '\0');
}

std::string parseError(const std::string& bytes) {
  try {
    SafetensorsFile::parse(bytes, "bad.safetensors");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("safetensors: every dtype round-trips bit-identically with metadata", "[safetensors]") {
  const float f[6] = {1.5f, -0.0f, 3e-38f, 1e30f, -7.25f, 0.1f};
  const double d[2] = {3.141592653589793, -1e-300};
  const int64_t i64[3] = {-1, 1LL << 40, 7};
  const int32_t i32[2] = {-5, 1 << 30};
  const uint8_t u8[4] = {0, 1, 254, 255};
  const uint8_t b[3] = {1, 0, 1};
  std::map<std::string, SafeTensorIn> in{{"f", {SafeDtype::F32, {2, 3}, view(f, sizeof f)}},
                                         {"d", {SafeDtype::F64, {2}, view(d, sizeof d)}},
                                         {"i64", {SafeDtype::I64, {3}, view(i64, sizeof i64)}},
                                         {"i32", {SafeDtype::I32, {1, 2}, view(i32, sizeof i32)}},
                                         {"u8", {SafeDtype::U8, {4}, view(u8, sizeof u8)}},
                                         {"b", {SafeDtype::BOOL, {3}, view(b, sizeof b)}},
                                         {"empty", {SafeDtype::F32, {0, 4}, {}}},
                                         {"scalar", {SafeDtype::F32, {}, view(f, 4)}}};
  const std::string bytes = encodeSafetensors(in, {{"step", "12"}});
  const auto path = std::filesystem::temp_directory_path() / "xmogen_safetensors_rt.safetensors";
  writeFileAtomically(path, bytes);
  const SafetensorsFile file = SafetensorsFile::read(path);
  REQUIRE(file.tensors().size() == in.size());
  CHECK(file.metadata().at("step") == "12");
  for (const auto& [name, t] : in) {
    const SafeTensorInfo& info = file.info(name);
    CHECK(info.dtype == t.dtype);
    CHECK(info.shape == t.shape);
    CHECK(file.hostBytes(name) == std::string(t.data));
  }
  // The data section starts 8-byte aligned and the first 8 bytes are the header length LE.
  uint64_t n = 0;
  std::memcpy(&n, bytes.data(), 8);
  CHECK((8 + n) % 8 == 0);
  const auto header = nlohmann::json::parse(bytes.substr(8, n));
  CHECK(header["f"]["dtype"] == "F32");
  CHECK(header["f"]["shape"] == nlohmann::json::array({2, 3}));
  std::filesystem::remove(path);
}

TEST_CASE("safetensors: the writer refuses a size that does not match the shape", "[safetensors]") {
  const float f[3] = {1, 2, 3};
  CHECK_THROWS_WITH(encodeSafetensors({{"w", {SafeDtype::F32, {2, 2}, view(f, sizeof f)}}}),
                    Catch::Contains("'w'") && Catch::Contains("needs 16 bytes, got 12"));
}

TEST_CASE("safetensors: broken files are refused naming the file and the tensor", "[safetensors]") {
  CHECK_THAT(parseError("abc"), Catch::Contains("bad.safetensors") && Catch::Contains("8-byte"));
  CHECK_THAT(parseError(rawFile("{}", 0).substr(0, 8) + "{"),
             Catch::Contains("does not fit"));  // length 2, only 1 byte present
  CHECK_THAT(parseError(rawFile("{\"a\":", 0)), Catch::Contains("not valid JSON"));
  CHECK_THAT(parseError(rawFile("[1]", 0)), Catch::Contains("not a JSON object"));
  CHECK_THAT(parseError(rawFile(R"({"w":{"dtype":"F16","shape":[1],"data_offsets":[0,2]}})", 2)),
             Catch::Contains("tensor 'w'") && Catch::Contains("F16"));
  CHECK_THAT(parseError(rawFile(R"({"w":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", 4)),
             Catch::Contains("tensor 'w'") && Catch::Contains("non-negative"));
  CHECK_THAT(parseError(rawFile(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,4]}})", 4)),
             Catch::Contains("tensor 'w'") && Catch::Contains("needs 8 bytes"));
  CHECK_THAT(parseError(rawFile(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", 4)),
             Catch::Contains("tensor 'w'") && Catch::Contains("truncated"));
  CHECK_THAT(parseError(rawFile(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[4,0]}})", 4)),
             Catch::Contains("tensor 'w'") && Catch::Contains("end before begin"));
  CHECK_THAT(parseError(rawFile(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                                R"("b":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})",
                                8)),
             Catch::Contains("tensor 'b' overlaps tensor 'a'"));
  CHECK_THAT(parseError(rawFile(R"({"a":{"dtype":"U8","shape":[2],"data_offsets":[2,4]}})", 4)),
             Catch::Contains("tensor 'a'") && Catch::Contains("hole"));
  CHECK_THAT(parseError(rawFile(R"({"a":{"dtype":"U8","shape":[2],"data_offsets":[0,2]}})", 5)),
             Catch::Contains("3 trailing bytes"));
  CHECK_THAT(parseError(rawFile(R"({"a":{"dtype":"U8","shape":[2],"data_offsets":[0]}})", 2)),
             Catch::Contains("tensor 'a'") && Catch::Contains("data_offsets"));
  CHECK_THAT(parseError(rawFile(R"({"__metadata__":{"k":3}})", 0)),
             Catch::Contains("__metadata__.k"));
  // An element count that would overflow 64 bits is refused, not wrapped.
  CHECK_THAT(parseError(rawFile(R"({"a":{"dtype":"F64","shape":[4294967296,4294967296],)"
                                R"("data_offsets":[0,0]}})",
                                0)),
             Catch::Contains("tensor 'a'"));
  CHECK_THROWS_WITH(SafetensorsFile::parse(rawFile("{}", 0), "ok.safetensors").info("x"),
                    Catch::Contains("ok.safetensors") && Catch::Contains("no tensor 'x'"));
}
