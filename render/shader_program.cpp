#include "render/shader_program.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "render/shader_sources.h"

namespace xmogen::render {

namespace {

// The driver's log of a shader or program (getiv/getlog: glGetShaderiv + glGetShaderInfoLog, or
// the program pair).
template <typename GetIv, typename GetLog>
std::string infoLog(GLuint object, GetIv getiv, GetLog getlog) {
  GLint length = 0;
  getiv(object, GL_INFO_LOG_LENGTH, &length);
  std::vector<char> log(static_cast<size_t>(std::max(length, 1)), '\0');
  getlog(object, length, nullptr, log.data());
  return log.data();
}

GLuint compile(const GlApi& gl, GLenum type, const std::string& name) {
  const std::string& source = shaderSource(name);
  const GLuint shader = gl.CreateShader(type);
  const char* text = source.c_str();
  gl.ShaderSource(shader, 1, &text, nullptr);
  gl.CompileShader(shader);
  GLint ok = 0;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    const std::string log = infoLog(shader, gl.GetShaderiv, gl.GetShaderInfoLog);
    gl.DeleteShader(shader);
    throw std::runtime_error("resources/shaders/" + name + " does not compile: " + log);
  }
  return shader;
}

}  // namespace

ShaderProgram::ShaderProgram(const GlApi& gl, const std::string& vertex,
                             const std::string& fragment)
    : gl_(gl) {
  const GLuint vs = compile(gl, GL_VERTEX_SHADER, vertex);
  GLuint fs = 0;
  try {
    fs = compile(gl, GL_FRAGMENT_SHADER, fragment);
  } catch (...) {
    gl.DeleteShader(vs);
    throw;
  }
  program_ = gl.CreateProgram();
  gl.AttachShader(program_, vs);
  gl.AttachShader(program_, fs);
  gl.LinkProgram(program_);
  gl.DeleteShader(vs);  // flagged: freed with the program
  gl.DeleteShader(fs);
  GLint ok = 0;
  gl.GetProgramiv(program_, GL_LINK_STATUS, &ok);
  if (!ok) {
    const std::string log = infoLog(program_, gl.GetProgramiv, gl.GetProgramInfoLog);
    gl.DeleteProgram(program_);
    throw std::runtime_error(vertex + " + " + fragment + " do not link: " + log);
  }
}

ShaderProgram::~ShaderProgram() { gl_.DeleteProgram(program_); }

GLint ShaderProgram::uniform(const char* name) {
  const auto it = uniforms_.find(name);
  if (it != uniforms_.end()) return it->second;
  const GLint location = gl_.GetUniformLocation(program_, name);
  uniforms_.emplace(name, location);
  return location;
}

}  // namespace xmogen::render
