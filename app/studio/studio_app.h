// xmogen-studio's start, run and stop, given its parsed options: the model, the project (opened
// when it exists, the autosave offered), the window or the offscreen host, the script, the
// frames, the screenshot, and the autosave of unsaved work on the way out.
#pragma once

#include "app/studio/studio_options.h"

namespace xmogen::studio {

// Returns the exit code. Throws ScriptError (a failed script command) and std::exception
// (anything else at run time) for main to print; both exit 1.
int runStudio(const StudioOptions& options);

}  // namespace xmogen::studio
