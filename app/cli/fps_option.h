// --fps for the verbs that write motion files (generate, edit, transition, export, convert).
#pragma once

#include <filesystem>
#include <vector>

#include "app/cli/args.h"

namespace xmogen::cli {

// Absent: `fallback` (0 = each format's own default, core/clip_export.h). Given: a rate in
// (0, 1000] that every one of `outs` can be written at (a .gif at most 50). Checked before any
// work, so that a long generation does not end in a refusal; UsageError otherwise.
double exportFpsOption(const Args& args, const std::vector<std::filesystem::path>& outs,
                       double fallback);

}  // namespace xmogen::cli
