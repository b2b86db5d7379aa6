// xmogen species condition NAME [NAME...]: the WordNet sense, hypernym chain and condition-vector
// cosines of species names (core/species_condition.h).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "core/species_condition.h"
#include "core/species_table.h"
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
    "  --species FILE  species table whose ids, display names and lemmas are accepted as\n"
    "                  names and offered as suggestions (default: the shipped\n"
    "                  resources/species.json, skipped when absent)\n"
    "  --vector        also print each name's condition vector\n"
    "\n"
    "An unknown name exits with code 1 and a message with near-miss suggestions.\n";

std::string joinChain(const std::vector<std::string>& synsets) {
  std::string out;
  for (const std::string& s : synsets) out += (out.empty() ? "" : " > ") + s;
  return out;
}

int runSpeciesCondition(const std::vector<std::string>& argv) {
  const Args args(argv, {"species"}, {"vector"});
  if (args.positionals().empty()) throw UsageError("give at least one species NAME");

  // The table's names are accepted as input (mapped to their WordNet lemma) and offered as
  // suggestions. The shipped table is optional here: WordNet alone can still answer.
  SpeciesTable loaded;
  const SpeciesTable* table = nullptr;
  if (args.has("species")) {
    loaded = SpeciesTable::load(args.get("species"));
    table = &loaded;
  } else if (std::filesystem::exists(resourceDir() / "species.json")) {
    table = &builtinSpecies();
  }
  std::vector<std::string> candidates;
  std::map<std::string, std::string> lemma_of;  // normalised id or display name -> lemma
  const std::vector<Species> no_rows;
  for (const Species& s : table ? table->all() : no_rows) {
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
