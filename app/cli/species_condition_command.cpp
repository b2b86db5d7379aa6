// xmogen species condition NAME [NAME...]: the WordNet sense, hypernym chain and condition-vector
// cosines of species names (core/species_condition.h).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "core/species_condition.h"
#include "core/wordnet_lookup.h"

namespace xmogen::cli {

namespace {

const char kUsage[] =
    "usage: xmogen species condition NAME [NAME...] [--species FILE] [--vector]\n"
    "\n"
    "Resolves each NAME to the WordNet noun sense used for the species condition vector and\n"
    "prints that sense, its hypernym chain and the cosine similarities between the names.\n"
    "NAME is a species id or display name from the species table (its WordNet lemma is used)\n"
    "or any WordNet noun for an animal or a person (\"okapi\", \"gray wolf\", "
    "\"Labrador_retriever\").\n"
    "\n"
    "  --species FILE  species.json whose ids, display names and lemmas are accepted as names\n"
    "                  and offered as suggestions (default: the shipped resources/species.json,\n"
    "                  skipped when absent)\n"
    "  --vector        also print each name's condition vector\n"
    "\n"
    "An unknown name exits with code 1 and a message with near-miss suggestions.\n";

// One row of species.json, reduced to the names this command needs.
struct NamedSpecies {
  std::string id, display_name, wordnet_lemma;
};

// Reads only id / display_name / wordnet_lemma, so this command does not depend on the full
// table loader; accepts a top-level array or {"species": [...]}.
std::vector<NamedSpecies> readSpeciesNames(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open species table '" + path.string() + "'");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("species table '" + path.string() +
                             "' is not valid JSON: " + e.what());
  }
  const nlohmann::json& rows = j.is_object() && j.contains("species") ? j["species"] : j;
  if (!rows.is_array())
    throw std::runtime_error("species table '" + path.string() +
                             "': expected an array of species or {\"species\": [...]}");
  std::vector<NamedSpecies> out;
  for (const nlohmann::json& r : rows) {
    if (!r.is_object()) continue;
    auto str = [&](const char* key) {
      return r.contains(key) && r[key].is_string() ? r[key].get<std::string>() : std::string();
    };
    out.push_back({str("id"), str("display_name"), str("wordnet_lemma")});
  }
  return out;
}

std::filesystem::path defaultSpeciesFile() {
  if (const char* dir = std::getenv("XMOGEN_RESOURCE_DIR"))
    return std::filesystem::path(dir) / "species.json";
  return std::filesystem::path(XMOGEN_RESOURCE_DIR) / "species.json";
}

std::string joinChain(const std::vector<std::string>& synsets) {
  std::string out;
  for (const std::string& s : synsets) out += (out.empty() ? "" : " > ") + s;
  return out;
}

int runSpeciesCondition(const std::vector<std::string>& argv) {
  const Args args(argv, {"species"}, {"vector"});
  if (args.positionals().empty()) throw UsageError("give at least one species NAME");

  std::vector<NamedSpecies> table;
  if (args.has("species")) {
    table = readSpeciesNames(args.get("species"));
  } else if (std::filesystem::exists(defaultSpeciesFile())) {
    table = readSpeciesNames(defaultSpeciesFile());
  }
  std::vector<std::string> candidates;
  std::map<std::string, std::string> lemma_of;  // normalised id or display name -> lemma
  for (const NamedSpecies& s : table) {
    for (const std::string& n : {s.id, s.display_name, s.wordnet_lemma})
      if (!n.empty()) candidates.push_back(n);
    if (s.wordnet_lemma.empty()) continue;
    for (const std::string& n : {s.id, s.display_name})
      if (!n.empty()) lemma_of[wordnet::normaliseLemma(n)] = s.wordnet_lemma;
  }

  // Resolve every name before printing anything, so one typo costs one run, not one per name.
  std::vector<HypernymChain> chains;
  std::vector<std::vector<float>> vectors;
  std::string errors;
  int failed = 0;
  for (const std::string& name : args.positionals()) {
    const auto it = lemma_of.find(wordnet::normaliseLemma(name));
    const std::string lemma = it == lemma_of.end() ? name : it->second;
    try {
      chains.push_back(animalHypernymChain(lemma, candidates));
      vectors.push_back(conditionFromChain(chains.back()));
    } catch (const UnknownSpeciesName& e) {
      errors += (errors.empty() ? "" : "\n") + std::string(e.what());
      ++failed;
    }
  }
  if (failed) throw std::runtime_error(errors);

  const std::vector<std::string>& names = args.positionals();
  for (size_t i = 0; i < chains.size(); ++i) {
    const HypernymChain& c = chains[i];
    std::cout << names[i];
    if (c.name != names[i]) std::cout << " -> " << c.name;
    std::cout << "  (WordNet noun sense " << c.sense_number << " of " << c.sense_count << ", "
              << (c.kind == HypernymChain::Kind::kAnimal ? "animal" : "person") << ")\n";
    std::cout << "  " << c.sense_gloss << "\n";
    std::cout << "  " << joinChain(c.synsets_from_leaf_to_root) << "\n";
    if (args.has("vector")) {
      std::cout << "  vector (" << vectors[i].size() << "):";
      char buf[32];
      for (float x : vectors[i]) {
        std::snprintf(buf, sizeof buf, " %.9g", x);
        std::cout << buf;
      }
      std::cout << "\n";
    }
  }
  if (chains.size() > 1) {
    size_t width = 6;
    for (const std::string& n : names) width = std::max(width, n.size() + 2);
    std::cout << "\ncosine similarity\n" << std::string(width, ' ');
    for (const std::string& n : names)
      std::cout << std::string(width > n.size() ? width - n.size() : 1, ' ') << n;
    std::cout << "\n";
    char buf[32];
    for (size_t i = 0; i < chains.size(); ++i) {
      std::cout << names[i] << std::string(width - names[i].size(), ' ');
      for (size_t j = 0; j < chains.size(); ++j) {
        std::snprintf(buf, sizeof buf, "%*.3f", static_cast<int>(width),
                      conditionSimilarity(vectors[i], vectors[j]));
        std::cout << buf;
      }
      std::cout << "\n";
    }
  }
  return 0;
}

}  // namespace

const Command kSpeciesConditionCommand = {
    "species", "condition", "WordNet sense, hypernym chain and condition cosines of species names",
    kUsage, runSpeciesCondition};

}  // namespace xmogen::cli
