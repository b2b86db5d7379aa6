// The GLSL sources of resources/shaders/, compiled into the library at build time (CMake
// embeds them), so that a binary renders wherever it is run from.
#pragma once

#include <string>

namespace xmogen::render {

// The source of resources/shaders/NAME ("mesh.vert", ...). Throws std::out_of_range for a name
// that is not there.
const std::string& shaderSource(const std::string& name);

}  // namespace xmogen::render
