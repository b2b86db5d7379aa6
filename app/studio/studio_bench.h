// `xmogen-studio --bench`: frame times of the headless studio while idle and while a
// generation runs on the job thread, in one run, so the ratio says what generating costs the UI.
// Prints figures only; the exit code does not depend on them.
#pragma once

#include "app/studio/studio_options.h"

namespace xmogen::studio {

// Runs the benchmark with options' --model, --threads and --size; returns the exit code (1 when
// no model opens or the generation fails).
int runStudioBench(const StudioOptions& options);

}  // namespace xmogen::studio
