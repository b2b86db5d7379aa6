#include "core/dataset_merge.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/dataset.h"
#include "core/dataset_writer.h"
#include "core/rng.h"

namespace xmogen {

namespace fs = std::filesystem;

namespace {

std::string folderName(const fs::path& dir) {
  fs::path p = fs::absolute(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  std::string name;
  for (char c : p.filename().string())
    name += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') ? c : '_';
  return name.empty() ? "dataset" : name;
}

// meta.jsonl lines as JSON objects by id (Dataset::open has validated them already).
std::map<std::string, nlohmann::json> readMetaLines(const fs::path& dir) {
  std::map<std::string, nlohmann::json> out;
  std::ifstream in(dir / "meta.jsonl");
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line != "\r") {
      nlohmann::json j = nlohmann::json::parse(line);
      out[j.at("id").get<std::string>()] = j;
    }
  return out;
}

bool sameBones(const BoneLengths& a, const BoneLengths& b) {
  for (int i = 0; i < kNumBones; ++i)
    if (std::abs(a[i] - b[i]) > 1e-6) return false;
  return true;
}

}  // namespace

std::vector<std::string> chooseUnseenSpecies(std::vector<std::string> candidates, int k,
                                             uint64_t seed) {
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  Rng rng(seed ^ 0x9e3779b97f4a7c15ull);
  // Fisher-Yates with our own generator: std::shuffle differs between standard libraries.
  for (int i = static_cast<int>(candidates.size()) - 1; i > 0; --i)
    std::swap(candidates[i], candidates[rng.below(i + 1)]);
  candidates.resize(std::min<size_t>(candidates.size(), std::max(k, 0)));
  std::sort(candidates.begin(), candidates.end());
  return candidates;
}

DatasetMergeSummary mergeDatasets(const DatasetMergeOptions& opt) {
  if (opt.inputs.empty()) throw std::runtime_error("no datasets to merge");
  if (opt.unseen < 0) throw std::runtime_error("--unseen must be >= 0");
  DatasetMergeSummary summary;

  // Open everything first: a bad input fails before anything is written. An --out that is an
  // input (or holds one) would be replaced by the merge's commit, losing that input.
  for (const fs::path& in : opt.inputs) refuseOutputOverlapping(in, opt.out, "input dataset");
  std::vector<Dataset> sets;
  std::vector<std::string> prefixes;
  std::map<std::string, int> prefix_count;
  for (const fs::path& in : opt.inputs) {
    sets.push_back(Dataset::open(in));
    std::string prefix = folderName(in);
    if (int n = prefix_count[prefix]++; n > 0) prefix += "_" + std::to_string(n + 1);
    prefixes.push_back(prefix);
  }

  // Species: union, first entry wins; plans must agree.
  std::vector<Species> species;
  std::map<std::string, std::string> species_origin;
  std::set<std::string> with_clips;
  for (size_t d = 0; d < sets.size(); ++d) {
    for (const ClipMeta& m : sets[d].clips()) with_clips.insert(m.species);
    for (const Species& s : sets[d].species().all()) {
      auto it = std::find_if(species.begin(), species.end(),
                             [&](const Species& e) { return e.id == s.id; });
      if (it == species.end()) {
        species.push_back(s);
        species_origin[s.id] = opt.inputs[d].string();
        continue;
      }
      if (it->plan != s.plan)
        throw std::runtime_error((opt.inputs[d] / "species.json").string() + ": species '" + s.id +
                                 "' is a " + std::string(bodyPlanName(s.plan)) + " here but a " +
                                 std::string(bodyPlanName(it->plan)) + " in " +
                                 species_origin[s.id] + "; one id must have one body plan");
      if (!sameBones(it->bones, s.bones))
        summary.warnings.push_back("species '" + s.id + "': bone lengths in " +
                                   opt.inputs[d].string() + " differ from " + species_origin[s.id] +
                                   "; keeping the lengths of " + species_origin[s.id]);
    }
  }

  std::vector<std::string> candidates;
  for (const Species& s : species)
    if (with_clips.count(s.id) && s.family != "human") candidates.push_back(s.id);
  if (opt.unseen > static_cast<int>(candidates.size()))
    throw std::runtime_error("--unseen " + std::to_string(opt.unseen) + ": only " +
                             std::to_string(candidates.size()) +
                             " non-human species have clips to hold out");
  summary.unseen = chooseUnseenSpecies(candidates, opt.unseen, opt.seed);
  const std::set<std::string> unseen(summary.unseen.begin(), summary.unseen.end());

  int total = 0, done = 0;
  for (const Dataset& d : sets) total += static_cast<int>(d.clips().size());
  DatasetWriter writer(opt.out, opt.force);
  for (size_t d = 0; d < sets.size(); ++d) {
    const Dataset& set = sets[d];
    std::map<std::string, int> source_split;
    for (int k = 0; k < 4; ++k)
      for (const std::string& id : set.split(kSplitNames[k])) source_split.emplace(id, k);
    auto meta = readMetaLines(set.dir());
    for (const ClipMeta& m : set.clips()) {
      if (m.frames < 2) {  // a dataset an older import wrote: nothing to learn from it
        summary.warnings.push_back(set.dir().string() + ": clip '" + m.id + "' has " +
                                   std::to_string(m.frames) +
                                   " frame(s), fewer than 2: left out of the merge");
        if (opt.progress) opt.progress(++done, total);
        continue;
      }
      // Prefixed ids can meet ("p" + "x_01" and "p_x" + "01"): the next free one.
      const std::string id = writer.unusedId(prefixes[d] + "_" + m.id);
      SplitIndex split;
      if (unseen.count(m.species)) {
        split = kTestUnseenSplit;
      } else {
        auto it = source_split.find(m.id);
        // A clip in no split file of its source is assigned like an importer does.
        split = it == source_split.end() ? hashSplit(m.id) : static_cast<SplitIndex>(it->second);
        if (split == kTestUnseenSplit) split = kTestSplit;
      }
      nlohmann::json j = meta.at(m.id);
      j["id"] = id;
      j["source_dataset"] = prefixes[d];
      j["source_id"] = m.id;
      writer.addClip(id, set.readClip(m.id), set.readCaptions(m.id), j.dump(), split);
      if (opt.progress) opt.progress(++done, total);
    }
  }
  for (int k = 0; k < 4; ++k) summary.split_sizes[k] = writer.splitSize(static_cast<SplitIndex>(k));
  summary.clips = writer.clipCount();
  if (writer.trainMoments().rows < 2)
    throw std::runtime_error("the merged train split is empty (every clip is held out?)");
  for (const Species& s : species) summary.species.push_back(s.id);
  writer.commit(SpeciesTable(species));
  return summary;
}

}  // namespace xmogen
