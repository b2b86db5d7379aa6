// One linked GLSL program from resources/shaders, with its uniforms looked up by name.
#pragma once

#include <string>
#include <unordered_map>

#include "render/gl_api.h"

namespace xmogen::render {

class ShaderProgram {
 public:
  // Compiles VERTEX and FRAGMENT (names in resources/shaders). Throws std::runtime_error with
  // the shader's name and the driver's log when either does not compile or they do not link.
  ShaderProgram(const GlApi& gl, const std::string& vertex, const std::string& fragment);
  ~ShaderProgram();
  ShaderProgram(const ShaderProgram&) = delete;
  ShaderProgram& operator=(const ShaderProgram&) = delete;

  void use() const { gl_.UseProgram(program_); }
  // -1 for a uniform the program does not have (optimised away): setting it is then a no-op,
  // as in GL itself.
  GLint uniform(const char* name);

 private:
  const GlApi& gl_;
  GLuint program_ = 0;
  std::unordered_map<std::string, GLint> uniforms_;
};

}  // namespace xmogen::render
