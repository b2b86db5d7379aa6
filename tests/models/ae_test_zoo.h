// A small procedural zoo for the stage-1 model tests: 150 clips of six species with clearly
// different skeletons (two humans, cat, dog, horse, giraffe), written once per test process
// into a temporary folder and removed at exit.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include <torch/torch.h>

#include "core/dataset.h"
#include "core/species_table.h"
#include "core/zoo_dataset.h"

namespace xmogen::test {

class AeTestZoo {
 public:
  AeTestZoo() {
    dir_ = std::filesystem::temp_directory_path() /
           ("xmogen_ae_zoo_" + std::to_string(static_cast<long>(::getpid())));
    ZooDatasetOptions options;
    options.out = dir_;
    options.clips = 150;
    options.seed = 7;
    options.species = {"human_adult_man", "human_child_8y", "domestic_cat",
                       "dog_labrador",    "horse",          "giraffe"};
    options.jobs = 1;  // the machine's cores are shared with other builds
    options.force = true;
    writeZooDataset(options, builtinSpecies());
    dataset_ = std::make_unique<Dataset>(Dataset::open(dir_));
  }
  ~AeTestZoo() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  const Dataset& dataset() const { return *dataset_; }

 private:
  std::filesystem::path dir_;
  std::unique_ptr<Dataset> dataset_;
};

// The zoo of this process (built on first use); also pins LibTorch to one thread so that tests
// sharing the machine stay fast and bit-reproducible.
inline const Dataset& aeTestZoo() {
  static AeTestZoo zoo;
  torch::set_num_threads(1);
  return zoo.dataset();
}

}  // namespace xmogen::test
