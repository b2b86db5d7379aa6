// The commit a bundle is made from, for its manifest's provenance.
#pragma once

#include <string>

namespace xmogen {

// XMOGEN_GIT_COMMIT when it is set (a run from a copied binary, or outside the checkout), else
// `git rev-parse HEAD` of the working folder; empty when neither works.
std::string gitCommit();

}  // namespace xmogen
