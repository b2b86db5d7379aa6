// Builds species rows from ../shared/species/measurements.csv: maps the measured segment lengths
// onto the 24 bones of our skeleton (DESIGN §2) per body plan. `xmogen species build` writes the
// result to resources/species.json; a test checks that the shipped file is what the CSV gives.
#pragma once

#include <filesystem>
#include <vector>

#include "core/species.h"

namespace xmogen {

// Throws std::runtime_error naming the file, line and column for missing or non-numeric values.
std::vector<Species> buildSpeciesFromCsv(const std::filesystem::path& csv_path);

}  // namespace xmogen
