// Model bundles (DESIGN §4 Checkpoints): a folder a person can inspect, and that numpy/PyTorch
// tools can read, holding everything inference needs:
//
//   DIR/manifest.json     {format_version, created_by, config, vocabulary, species, stats,
//                          files: {"gen.safetensors": {sha256, bytes, tensors: {name: {dtype,
//                          shape}}}, ...}}
//   DIR/PART.safetensors  one per part (textenc, cgae, ae, mcm, gen, ...)
//
// Validity rules (Bundle::open refuses anything else, naming the folder or file and the field):
//  1. manifest.json is a JSON object with an integer format_version <= kBundleFormatVersion;
//  2. every listed file exists, has the listed size and sha256, and holds exactly the listed
//     tensors with the listed shapes;
//  3. loadInto() finds every tensor of the module with the module's shape, and no extra one.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <torch/torch.h>
#include <nlohmann/json.hpp>

#include "core/feature_stats.h"
#include "models/model_config.h"
#include "models/tensor_file.h"

namespace xmogen {

// Bumped whenever a reader of the old layout would misread a new bundle.
constexpr int kBundleFormatVersion = 1;

// Builds a bundle in DIR.partial-PID and moves it into place on commit(): a crash at any moment
// leaves either the old bundle or the new one at DIR, never a mixture.
class BundleWriter {
 public:
  explicit BundleWriter(std::filesystem::path dir);

  // `git_commit` empty: taken from the XMOGEN_GIT_COMMIT environment variable when set.
  void setCreatedBy(const std::string& command_line, uint64_t seed,
                    const std::string& git_commit = "");
  void setConfig(const ModelConfig& config);
  // A config of another kind of bundle (the evaluator's); a JSON object with a string "name".
  void setConfig(nlohmann::json config);
  void setVocabulary(nlohmann::json vocabulary);  // opaque: the text part owns its layout
  void setSpecies(nlohmann::json species);        // the species.json content
  void setStats(const FeatureStats& stats);
  // Any extra field a stage needs (for example the length estimator's range); not a reserved key.
  void setExtra(const std::string& key, nlohmann::json value);

  // A part replaces an earlier part of the same name. Names are [A-Za-z0-9_-]+.
  void addPart(const std::string& name, const TensorMap& tensors);
  void addModule(const std::string& name, const torch::nn::Module& module);

  // Writes everything and renames into place; throws naming the path on failure (the previous
  // bundle at DIR, if any, is then untouched).
  void commit();

 private:
  std::filesystem::path dir_;
  nlohmann::json manifest_;
  std::map<std::string, std::string> parts_;  // part name -> encoded safetensors bytes
};

class Bundle {
 public:
  // Reads manifest.json and verifies rules 1-2 (hashing every file).
  static Bundle open(const std::filesystem::path& dir);

  int formatVersion() const { return manifest_.at("format_version").get<int>(); }
  const nlohmann::json& manifest() const { return manifest_; }
  const nlohmann::json& config() const { return manifest_.at("config"); }
  std::string configName() const;
  const nlohmann::json& vocabulary() const { return manifest_.at("vocabulary"); }
  const nlohmann::json& species() const { return manifest_.at("species"); }
  // Throws naming the manifest when the bundle holds no stats.
  FeatureStats stats() const;
  std::vector<std::string> parts() const;
  bool hasPart(const std::string& part) const;
  const std::filesystem::path& dir() const { return dir_; }

  TensorMap tensors(const std::string& part) const;
  // Rule 3; the message names the tensor, the file and both shapes.
  void loadInto(const std::string& part, torch::nn::Module& module) const;

 private:
  std::filesystem::path partPath(const std::string& part) const;
  std::filesystem::path dir_;
  nlohmann::json manifest_;
};

}  // namespace xmogen
