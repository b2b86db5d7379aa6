#include "models/bundle.h"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>
#include <cmath>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/safetensors.h"
#include "core/sha256.h"

namespace xmogen {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kManifestName = "manifest.json";

bool validPartName(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// Swaps two paths atomically where the kernel and file system allow it (Linux renameat2
// RENAME_EXCHANGE); returns false where they do not, and the caller falls back to two renames.
bool exchangePaths(const fs::path& a, const fs::path& b) {
#ifdef RENAME_EXCHANGE
  return ::renameat2(AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), RENAME_EXCHANGE) == 0;
#else
  (void)a;
  (void)b;
  return false;
#endif
}

// fsync on a folder makes the renames inside it durable (the files were synced when written).
void syncDir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

json tensorListing(const SafetensorsFile& file) {
  json out = json::object();
  for (const auto& [name, info] : file.tensors())
    out[name] = {{"dtype", safeDtypeName(info.dtype)}, {"shape", info.shape}};
  return out;
}

}  // namespace

BundleWriter::BundleWriter(fs::path dir) : dir_(std::move(dir)) {
  manifest_ = {{"format_version", kBundleFormatVersion},
               {"created_by", json::object()},
               {"config", json::object()},
               {"vocabulary", nullptr},
               {"species", nullptr},
               {"stats", nullptr},
               {"files", json::object()}};
}

void BundleWriter::setCreatedBy(const std::string& command_line, uint64_t seed,
                                const std::string& git_commit) {
  std::string commit = git_commit;
  if (commit.empty())
    if (const char* env = std::getenv("XMOGEN_GIT_COMMIT")) commit = env;
  manifest_["created_by"] = {{"command_line", command_line},
                             {"seed", seed},
                             {"git_commit", commit.empty() ? json(nullptr) : json(commit)},
                             {"created_utc", utcNow()}};
}

void BundleWriter::setConfig(const ModelConfig& config) {
  manifest_["config"] = json::parse(modelConfigJson(config));
}

void BundleWriter::setConfig(json config) {
  if (!config.is_object() || !config.contains("name") || !config["name"].is_string())
    throw std::invalid_argument("bundle " + dir_.string() +
                                ": config: expected an object with a string name");
  manifest_["config"] = std::move(config);
}

void BundleWriter::setVocabulary(json vocabulary) {
  manifest_["vocabulary"] = std::move(vocabulary);
}
void BundleWriter::setSpecies(json species) { manifest_["species"] = std::move(species); }

void BundleWriter::setStats(const FeatureStats& stats) {
  manifest_["stats"] = {{"mean", std::vector<float>(stats.mean.begin(), stats.mean.end())},
                        {"std", std::vector<float>(stats.std.begin(), stats.std.end())}};
}

void BundleWriter::setExtra(const std::string& key, json value) {
  static const char* kReserved[] = {"format_version", "created_by", "config", "vocabulary",
                                    "species",        "stats",      "files"};
  for (const char* r : kReserved)
    if (key == r)
      throw std::invalid_argument("bundle " + dir_.string() + ": '" + key +
                                  "' is a reserved manifest field");
  manifest_[key] = std::move(value);
}

void BundleWriter::addPart(const std::string& name, const TensorMap& tensors) {
  if (!validPartName(name))
    throw std::invalid_argument("bundle " + dir_.string() + ": part name '" + name +
                                "' must be letters, digits, '_' or '-'");
  parts_[name] = encodeTensors(tensors);
}

void BundleWriter::addModule(const std::string& name, const torch::nn::Module& module) {
  addPart(name, moduleTensors(module));
}

void BundleWriter::commit() {
  const fs::path target = fs::absolute(dir_).lexically_normal();
  const fs::path parent = target.parent_path();
  const std::string pid = std::to_string(static_cast<long>(::getpid()));
  const fs::path partial = target.string() + ".partial-" + pid;
  std::error_code ec;
  fs::create_directories(parent, ec);
  fs::remove_all(partial, ec);  // a leftover of this PID's earlier failed commit
  if (!fs::create_directory(partial, ec))
    throw std::runtime_error(partial.string() + ": cannot create folder: " + ec.message());
  try {
    json files = json::object();
    for (const auto& [name, bytes] : parts_) {
      const std::string file = name + ".safetensors";
      writeFileAtomically(partial / file, bytes);
      files[file] = {{"sha256", sha256Hex(bytes)},
                     {"bytes", bytes.size()},
                     {"tensors", tensorListing(SafetensorsFile::parse(bytes, file))}};
    }
    json manifest = manifest_;
    manifest["files"] = files;
    // Written last: a folder with a manifest has all of its files.
    writeFileAtomically(partial / kManifestName, manifest.dump(2) + "\n");
    syncDir(partial);

    if (fs::exists(target)) {
      if (!exchangePaths(partial, target)) {
        // No atomic exchange here: move the old bundle aside, then the new one in. A crash in
        // between leaves the complete new bundle at DIR.partial-PID and the old at DIR.old-PID.
        const fs::path old = target.string() + ".old-" + pid;
        fs::remove_all(old, ec);
        fs::rename(target, old);
        fs::rename(partial, target);
        fs::remove_all(old, ec);
      } else {
        fs::remove_all(partial, ec);  // now holds the previous bundle
      }
    } else {
      fs::rename(partial, target);
    }
    syncDir(parent);
  } catch (const std::exception& e) {
    fs::remove_all(partial, ec);
    throw std::runtime_error("bundle " + target.string() + ": commit failed: " + e.what());
  }
}

Bundle Bundle::open(const fs::path& dir) {
  Bundle b;
  b.dir_ = dir;
  const fs::path manifest_path = dir / kManifestName;
  if (!fs::exists(manifest_path))
    throw std::runtime_error("bundle " + dir.string() + ": no " + kManifestName +
                             " (not a bundle folder)");
  const std::string where = manifest_path.string();
  try {
    b.manifest_ = json::parse(readFile(manifest_path));
  } catch (const json::exception& e) {
    throw std::runtime_error(where + ": not valid JSON: " + e.what());
  }
  auto fail = [&](const std::string& what) { throw std::runtime_error(where + ": " + what); };
  if (!b.manifest_.is_object()) fail("expected a JSON object");
  const json& m = b.manifest_;
  if (!m.contains("format_version") || !m["format_version"].is_number_integer())
    fail("format_version: expected an integer");
  const int version = m["format_version"].get<int>();
  if (version > kBundleFormatVersion)
    fail("bundle format " + std::to_string(version) + " is newer than this build's " +
         std::to_string(kBundleFormatVersion) + ": update xmogen to read it");
  if (version < 1) fail("format_version " + std::to_string(version) + " is not valid");
  for (const char* key : {"config", "files"})
    if (!m.contains(key) || !m[key].is_object()) fail(std::string(key) + ": expected an object");
  for (const char* key : {"created_by", "vocabulary", "species", "stats"})
    if (!m.contains(key)) fail(std::string(key) + ": missing");

  for (const auto& [file, entry] : m["files"].items()) {
    const std::string at = "files." + file + ": ";
    if (!entry.is_object() || !entry.contains("sha256") || !entry["sha256"].is_string() ||
        !entry.contains("bytes") || !entry["bytes"].is_number_unsigned() ||
        !entry.contains("tensors") || !entry["tensors"].is_object())
      fail(at + "expected {sha256, bytes, tensors}");
    if (file.find('/') != std::string::npos || file.size() < 13 ||
        file.substr(file.size() - 12) != ".safetensors")
      fail(at + "expected a NAME.safetensors file inside the bundle folder");
    const fs::path path = dir / file;
    if (!fs::exists(path))
      throw std::runtime_error("bundle " + dir.string() + ": tensor file " + file +
                               " listed in the manifest is missing");
    const uint64_t bytes = fs::file_size(path);
    const std::string expected = entry["sha256"].get<std::string>();
    const std::string actual = sha256File(path);
    if (actual != expected || bytes != entry["bytes"].get<uint64_t>())
      throw std::runtime_error("bundle " + dir.string() + ": tensor file " + file +
                               " changed: sha256 " + actual + " (" + std::to_string(bytes) +
                               " bytes), expected " + expected + " (" +
                               std::to_string(entry["bytes"].get<uint64_t>()) + " bytes)");
  }
  return b;
}

std::string Bundle::configName() const {
  const json& c = config();
  return c.contains("name") && c["name"].is_string() ? c["name"].get<std::string>() : "";
}

FeatureStats Bundle::stats() const {
  const json& s = manifest_.at("stats");
  const std::string where = (dir_ / kManifestName).string() + ": stats";
  if (!s.is_object() || !s.contains("mean") || !s.contains("std"))
    throw std::runtime_error(where + ": this bundle holds no normalisation statistics");
  FeatureStats out;
  for (const char* key : {"mean", "std"}) {
    const json& a = s[key];
    if (!a.is_array() || a.size() != out.mean.size())
      throw std::runtime_error(where + "." + key + ": expected " + std::to_string(out.mean.size()) +
                               " numbers");
    const bool is_std = std::string(key) == "std";
    auto& dst = is_std ? out.std : out.mean;
    for (size_t i = 0; i < dst.size(); ++i) {
      const double v = a[i].is_number() ? a[i].get<double>() : NAN;
      if (!std::isfinite(v) || std::abs(v) > 1e30 || (is_std && v <= 0))
        throw std::runtime_error(where + "." + key + "[" + std::to_string(i) + "]: " + a[i].dump() +
                                 ", expected a finite number" + (is_std ? " > 0" : ""));
      dst[i] = static_cast<float>(v);
    }
  }
  return out;
}

std::vector<std::string> Bundle::parts() const {
  std::vector<std::string> out;
  for (const auto& [file, entry] : manifest_.at("files").items())
    out.push_back(file.substr(0, file.size() - 12));
  return out;
}

bool Bundle::hasPart(const std::string& part) const {
  return manifest_.at("files").contains(part + ".safetensors");
}

fs::path Bundle::partPath(const std::string& part) const {
  if (!hasPart(part)) {
    std::string list;
    for (const std::string& p : parts()) list += (list.empty() ? "" : ", ") + p;
    throw std::runtime_error("bundle " + dir_.string() + ": no part '" + part + "' (it has " +
                             (list.empty() ? "none" : list) + ")");
  }
  return dir_ / (part + ".safetensors");
}

TensorMap Bundle::tensors(const std::string& part) const {
  const fs::path path = partPath(part);
  const std::string file = part + ".safetensors";
  const json& entry = manifest_.at("files").at(file);
  std::string bytes = readFile(path);
  // Hashed again: the file may have changed since open(), and the bytes are in memory anyway.
  const std::string actual = sha256Hex(bytes);
  if (actual != entry["sha256"].get<std::string>())
    throw std::runtime_error("bundle " + dir_.string() + ": tensor file " + file +
                             " changed: sha256 " + actual + ", expected " +
                             entry["sha256"].get<std::string>());
  const SafetensorsFile st = SafetensorsFile::parse(std::move(bytes), path.string());
  if (tensorListing(st) != entry["tensors"])
    throw std::runtime_error(path.string() +
                             ": tensors differ from the manifest's listing of this file");
  return tensorsFromSafetensors(st);
}

void Bundle::loadInto(const std::string& part, torch::nn::Module& module) const {
  loadModuleTensors(module, tensors(part), partPath(part).string());
}

}  // namespace xmogen
