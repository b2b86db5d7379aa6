// Fine-tuning (`xmogen train ae|mcm|gen --init BUNDLE`): a stage that starts from a trained
// bundle's weights instead of random ones, so a researcher adapts the shipped model to their own
// motion (an imported BVH set, a merged dataset) in a few hundred steps rather than the recipe's
// hours.
//
// What carries over, and why:
//  - The stage's modules, parameters and buffers: the AE's (with its feature statistics), the
//    MCM's (with its bone statistics), the generator's (with its latent statistics) and the
//    length estimator's. The statistics are the init's because the weights were trained in the
//    space they define.
//  - The feature statistics that normalise the new data: the init bundle's, not the dataset's.
//    Normalised by its own statistics the new data would enter the AE in another space than the
//    one its weights learned, and a fine-tuned AE would no longer match the generator and MCM it
//    is shipped with.
//  - The species table: the init's, with the dataset's species it does not list added, so the
//    fine-tuned bundle still knows every species the init knew (a dataset imported for one dog
//    lists only that dog).
// What does not: a module whose part does not fit (another shape, or another layout in an
// integer tensor: the length estimator's token range when the new clips span other lengths)
// trains from scratch, and the stage's manifest record says which and why. The optimizer, its
// warm-up and cosine schedule start afresh (the config's, over --steps).
//
// A new --out starts as a copy of the init bundle (every part, the manifest's records); an
// existing --out must already hold the init's statistics (it was fine-tuned from the same init).
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>
#include <nlohmann/json.hpp>

#include "models/bundle.h"
#include "models/model_config.h"

namespace xmogen {

// The stages that fine-tune (ae, mcm, gen). textenc keeps the vocabulary it was trained with and
// cgae trains in seconds from the species table, so neither takes --init.
bool stageTakesInit(const std::string& stage);

// Opens the --init bundle for `stage` of `config`. Throws std::invalid_argument for a stage that
// takes no --init, std::runtime_error naming the folder when it is not a bundle, was made with
// another config, has no feature statistics, or lacks the stage's own part.
Bundle openInitBundle(const std::filesystem::path& dir, const ModelConfig& config,
                      const std::string& stage);

// The parts a stage's modules come from: ae -> ae, mcm -> mcm, gen -> gen and length.
std::vector<std::string> initParts(const std::string& stage);

// Why `module` cannot start from the part `part` of `init` ("" when it can): a tensor missing
// on either side or of another shape, or an integer tensor (a layout, such as a token range)
// that differs.
std::string initMismatch(const Bundle& init, const std::string& part,
                         const torch::nn::Module& module);

// Loads each module from the init part of its name where it fits; the record of what happened,
// for the stage's manifest entry: {"bundle": DIR, "loaded": {NAME: SHA256}, "fresh": {NAME: WHY}}.
nlohmann::json initialiseFromBundle(
    const Bundle& init,
    const std::vector<std::pair<std::string, std::shared_ptr<torch::nn::Module>>>& modules);

// What a checkpoint records of the init (models/train_resume.h): the stage's parts' sha256s, or
// "none" for a run that started from random weights.
std::string initIdentity(const Bundle* init, const std::string& stage);

// The init's species table with the dataset's species it does not list appended (both in the
// species.json layout; the init's entries win for the ids both have).
nlohmann::json mergedSpeciesTable(const nlohmann::json& init_species,
                                  const nlohmann::json& dataset_species);

}  // namespace xmogen
