#include "models/variant_training.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "models/bundle.h"
#include "models/config_variants.h"
#include "models/model_config.h"

namespace xmogen {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

bool contains(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

std::string joined(const std::vector<std::string>& v) {
  if (v.empty()) return "none";
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// Rule 1 of variant_training.h.
std::vector<std::string> stagesFedBy(const std::string& key) {
  const std::string section = key.substr(0, key.find('.'));
  const std::string field = key.substr(key.find('.') + 1);
  if (section == "text") return {"textenc"};
  if (section == "cgae" || section == "ae" || section == "mcm") return {section};
  if (section == "mtrans" || section == "flow") return {"gen"};
  if (section == "sample") return {};
  // train.*
  for (const std::string& stage : trainStages())
    if (field == stage + "_steps") return {stage};
  if (field == "window_frames") return {"ae", "mcm"};
  if (field == "gen_max_frames" || field == "ema_decay") return {"gen"};
  if (field == "log_every" || field == "checkpoint_every") return {};
  return trainStages();
}

// The bundle parts a stage writes (stage_training.h).
std::vector<std::string> partsOf(const std::string& stage) {
  if (stage == "gen") return {"gen", "length"};
  return {stage};
}

// The stages whose parts a stage reads (rule 2).
std::vector<std::string> inputsOf(const std::string& stage) {
  if (stage == "mcm") return {"ae"};
  if (stage == "gen") return {"textenc", "ae", "mcm"};
  return {};
}

ModelConfig variantOf(const StageRunOptions& o) {
  return variantConfig(builtinModelConfig(o.config), o.variant);
}

}  // namespace

VariantPlan planVariantRun(const StageRunOptions& o) {
  if (o.variant.empty()) throw std::invalid_argument("--from needs --variant NAME");
  if (o.from.empty()) throw std::invalid_argument("no --from bundle given");
  const ModelConfig variant = variantOf(o);
  if (!fs::exists(o.from / "manifest.json"))
    throw std::runtime_error("--from " + o.from.string() + ": not a bundle (no manifest.json)");
  const Bundle from = Bundle::open(o.from);
  if (from.configName() != o.config)
    throw std::runtime_error("--from " + o.from.string() + " was made with config '" +
                             from.configName() + "', not '" + o.config +
                             "': a variant starts from a bundle of its base config");
  const ModelConfig base = parseModelConfig(from.config().dump(), o.from.string() + ": config");
  if (o.data.empty()) throw std::invalid_argument("no dataset given");
  if (!fs::is_directory(o.data))
    throw std::runtime_error("dataset " + o.data.string() + ": no such folder");
  const FeatureStats a = from.stats(), b = Dataset::open(o.data).readStats();
  for (size_t i = 0; i < a.mean.size(); ++i)
    if (std::abs(a.mean[i] - b.mean[i]) > 1e-5f || std::abs(a.std[i] - b.std[i]) > 1e-5f)
      throw std::runtime_error("--from " + o.from.string() +
                               " was trained on data with other feature statistics than " +
                               o.data.string() + ": its parts would not fit this dataset");
  if (fs::exists(o.bundle) && !(fs::is_directory(o.bundle) && fs::is_empty(o.bundle))) {
    if (!fs::exists(o.bundle / "manifest.json"))
      throw std::runtime_error(
          o.bundle.string() +
          " exists and is not a bundle (no manifest.json): choose another --out");
    const Bundle out = Bundle::open(o.bundle);
    if (out.configName() != variant.name)
      throw std::runtime_error("bundle " + o.bundle.string() + " was made with config '" +
                               out.configName() + "', not '" + variant.name +
                               "': choose another --out");
  }
  if (fs::weakly_canonical(o.from) == fs::weakly_canonical(o.bundle))
    throw std::invalid_argument("--from and --out are the same bundle " + o.bundle.string());

  VariantPlan plan;
  plan.config_name = variant.name;
  plan.changed = differingConfigFields(base, variant);
  std::set<std::string> stale;
  for (const std::string& key : plan.changed)
    for (const std::string& stage : stagesFedBy(key)) stale.insert(stage);
  const bool quantised = variant.ae.bottleneck != "none";
  for (const std::string& stage : trainStages()) {  // pipeline order: inputs come first
    bool is_stale = stale.count(stage) > 0;
    for (const std::string& part : partsOf(stage)) is_stale = is_stale || !from.hasPart(part);
    for (const std::string& input : inputsOf(stage)) is_stale = is_stale || stale.count(input);
    if (!is_stale) {
      plan.copied.push_back(stage);
      continue;
    }
    stale.insert(stage);
    if (quantised && (stage == "mcm" || stage == "gen"))
      plan.dropped.push_back(stage);
    else
      plan.retrained.push_back(stage);
  }
  return plan;
}

void copyVariantParts(const StageRunOptions& o, const VariantPlan& plan) {
  const Bundle from = Bundle::open(o.from);
  std::optional<Bundle> out;
  if (fs::exists(o.bundle / "manifest.json")) out = Bundle::open(o.bundle);
  BundleWriter w(o.bundle);
  w.setConfig(variantOf(o));
  json stages = json::object();
  if (out) {
    // Everything the bundle already holds stays (as stage_training.cpp's writeBundle keeps it).
    const json& m = out->manifest();
    if (!m.at("vocabulary").is_null()) w.setVocabulary(m.at("vocabulary"));
    static const std::set<std::string> kReserved{
        "format_version", "created_by", "config", "vocabulary", "species", "stats", "files"};
    for (const auto& [key, value] : m.items()) {
      if (kReserved.count(key)) continue;
      if (key == "stages")
        stages = value;
      else
        w.setExtra(key, value);
    }
    for (const std::string& part : out->parts()) w.addPart(part, out->tensors(part));
  }
  w.setSpecies(from.species());
  w.setStats(from.stats());
  const json& from_files = from.manifest().at("files");
  const json from_stages = from.manifest().value("stages", json::object());
  for (const std::string& stage : plan.copied) {
    json hashes = json::object();
    for (const std::string& part : partsOf(stage)) {
      // The safetensors encoding is canonical (sorted names, no metadata): the same tensors give
      // the same bytes, so the copy keeps the part's sha256 (the tests check it).
      w.addPart(part, from.tensors(part));
      hashes[part] = from_files.at(part + ".safetensors").at("sha256");
    }
    if (stage == "textenc") w.setVocabulary(from.vocabulary());
    if (stage == "gen" && from.manifest().contains("length_range"))
      w.setExtra("length_range", from.manifest().at("length_range"));
    json record = from_stages.value(stage, json::object());
    record["copied_from"] = {{"bundle", fs::absolute(o.from).lexically_normal().string()},
                             {"config", from.configName()},
                             {"sha256", hashes}};
    stages[stage] = record;
  }
  w.setExtra("stages", stages);
  w.setCreatedBy(o.command_line, o.seed);
  w.commit();
}

std::vector<std::string> startVariantRun(const StageRunOptions& o,
                                         const std::vector<std::string>& requested,
                                         std::string* summary) {
  const VariantPlan plan = planVariantRun(o);
  std::vector<std::string> stages = requested.empty() ? plan.retrained : requested;
  for (const std::string& stage : stages)
    if (contains(plan.copied, stage))
      throw std::runtime_error("variant '" + o.variant + "' does not change stage " + stage +
                               " (it differs from " + o.from.string() + " in " +
                               joined(plan.changed) + "): its part is copied, not trained; " +
                               "train one of " + joined(plan.retrained) + " or `all`");
  // Every stage to train must find its upstream parts (copied, trained earlier in this run, or
  // already in --out) — checked before anything is written, so a refused run leaves no --out.
  for (size_t i = 0; i < stages.size(); ++i)
    for (const std::string& need : stagePrerequisites(stages[i])) {
      const bool earlier =
          std::find(stages.begin(), stages.begin() + i, need) != stages.begin() + i;
      if (contains(plan.copied, need) || earlier ||
          std::filesystem::exists(o.bundle / (need + ".safetensors")))
        continue;
      throw std::runtime_error("variant '" + o.variant + "': stage " + stages[i] + " needs the '" +
                               need + "' part, which this variant retrains: run `xmogen train " +
                               need + " --variant " + o.variant + "` (or `all`) first");
    }
  // Data parallel (stage_training.h): a stage that cannot split is refused before the copy, and
  // every rank plans alike; rank 0 copies, the others wait.
  const std::string bottleneck = variantOf(o).ae.bottleneck;
  for (const std::string& stage : stages) checkDataParallelStage(stage, bottleneck);
  if (dataParallelRank().rank == 0) copyVariantParts(o, plan);
  dataParallelBarrier();
  if (summary)
    *summary = "variant " + plan.config_name + " from " + o.from.string() + " (changes " +
               joined(plan.changed) + "): copied " + joined(plan.copied) + "; trains " +
               joined(stages) +
               (plan.dropped.empty() ? "" : "; leaves out " + joined(plan.dropped));
  return stages;
}

}  // namespace xmogen
