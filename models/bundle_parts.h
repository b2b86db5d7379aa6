// Modules rebuilt from a bundle's parts (models/bundle.h): sizes come from the manifest's config
// and, where a part's size is data-dependent (the CGAE's anchor count, the length estimator's
// range and width), from the saved tensors themselves; Bundle::loadInto then checks every shape.
// Used by XMoGenModel and by the verbs that need one part only (`xmogen tpose`).
#pragma once

#include "core/species_table.h"
#include "models/bundle.h"
#include "models/cgae.h"
#include "models/length_estimator.h"
#include "models/model_config.h"

namespace xmogen {

// The manifest's config and species table, through the same validation as files on disk.
ModelConfig bundleConfig(const Bundle& bundle);
SpeciesTable bundleSpecies(const Bundle& bundle);

// Every loader throws std::runtime_error naming the bundle and the part when it is missing or
// does not fit. The modules come back in eval mode.
Cgae loadCgaePart(const Bundle& bundle, const CgaeConfig& config);
LengthEstimator loadLengthPart(const Bundle& bundle, int64_t text_width);

}  // namespace xmogen
