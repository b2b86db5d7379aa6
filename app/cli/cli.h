// The `xmogen` command line: `xmogen VERB [SUBVERB] [options]`.
// Exit codes: 0 success, 1 runtime error (bad file, failed write), 2 usage error.
#pragma once

namespace xmogen::cli {

int run(int argc, char** argv);

}  // namespace xmogen::cli
