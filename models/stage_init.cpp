#include "models/stage_init.h"

#include <set>
#include <stdexcept>

#include "models/tensor_file.h"

namespace xmogen {

namespace fs = std::filesystem;
using json = nlohmann::json;

bool stageTakesInit(const std::string& stage) {
  return stage == "ae" || stage == "mcm" || stage == "gen";
}

std::vector<std::string> initParts(const std::string& stage) {
  if (stage == "gen") return {"gen", "length"};
  if (stageTakesInit(stage)) return {stage};
  return {};
}

Bundle openInitBundle(const fs::path& dir, const ModelConfig& config, const std::string& stage) {
  if (!stageTakesInit(stage))
    throw std::invalid_argument(
        "--init fine-tunes ae, mcm or gen, not " + stage +
        (stage == "textenc" ? " (its vocabulary is fixed when it is trained)"
         : stage == "cgae"  ? " (it trains in seconds from the species table)"
                            : ""));
  if (!fs::exists(dir / "manifest.json"))
    throw std::runtime_error("--init " + dir.string() + ": not a model bundle (no manifest.json)");
  Bundle init = Bundle::open(dir);
  if (init.configName() != config.name)
    throw std::runtime_error("--init " + dir.string() + " was made with config '" +
                             init.configName() + "', not '" + config.name +
                             "': fine-tune with the config it was made with (--config)");
  if (init.manifest().at("stats").is_null())
    throw std::runtime_error("--init " + dir.string() +
                             " has no feature statistics (its ae was never trained)");
  if (!init.hasPart(stage))
    throw std::runtime_error("--init " + dir.string() + " has no '" + stage +
                             "' part to start from: train it there first, or leave out --init");
  return init;
}

std::string initMismatch(const Bundle& init, const std::string& part,
                         const torch::nn::Module& module) {
  if (!init.hasPart(part)) return "the init bundle has no '" + part + "' part";
  const TensorMap source = init.tensors(part);
  const TensorMap target = moduleTensors(module);
  for (const auto& [name, t] : target) {
    const auto it = source.find(name);
    if (it == source.end()) return "tensor '" + name + "' is not in the init's part";
    if (it->second.sizes() != t.sizes())
      return "tensor '" + name + "' is " + shapeString(it->second.sizes()) + " in the init, " +
             shapeString(t.sizes()) + " here";
    // Integer tensors are layouts (the length estimator's token range, index tables): weights
    // trained for another layout would mean other things.
    if (!t.is_floating_point() && !torch::equal(it->second.to(t.dtype()), t))
      return "tensor '" + name + "' (a layout) differs: the new data spans another range";
  }
  for (const auto& [name, t] : source)
    if (!target.count(name)) return "tensor '" + name + "' of the init is not part of the model";
  return "";
}

json initialiseFromBundle(
    const Bundle& init,
    const std::vector<std::pair<std::string, std::shared_ptr<torch::nn::Module>>>& modules) {
  json loaded = json::object(), fresh = json::object();
  for (const auto& [name, module] : modules) {
    const std::string why = initMismatch(init, name, *module);
    if (!why.empty()) {
      fresh[name] = why;
      continue;
    }
    init.loadInto(name, *module);
    loaded[name] = init.manifest().at("files").at(name + ".safetensors").at("sha256");
  }
  return {{"bundle", fs::absolute(init.dir()).lexically_normal().string()},
          {"loaded", loaded},
          {"fresh", fresh}};
}

std::string initIdentity(const Bundle* init, const std::string& stage) {
  if (!init) return "none";
  std::string out;
  for (const std::string& part : initParts(stage)) {
    const json& files = init->manifest().at("files");
    const std::string file = part + ".safetensors";
    out += (out.empty() ? "" : ",") + part + ":" +
           (files.contains(file) ? files.at(file).at("sha256").get<std::string>() : "-");
  }
  return out;
}

json mergedSpeciesTable(const json& init_species, const json& dataset_species) {
  json merged = init_species;
  std::set<std::string> ids;
  for (const json& s : merged.at("species")) ids.insert(s.at("id").get<std::string>());
  for (const json& s : dataset_species.at("species"))
    if (ids.insert(s.at("id").get<std::string>()).second) merged["species"].push_back(s);
  return merged;
}

}  // namespace xmogen
