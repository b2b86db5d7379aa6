#include "render/gl_api.h"

#include <stdexcept>

namespace xmogen::render {

GlApi loadGlApi(GlProcLoader load) {
  GlApi gl;
  std::string missing;
#define XMOGEN_GL_LOAD(type, name)                    \
  gl.name = reinterpret_cast<type>(load("gl" #name)); \
  if (!gl.name) missing += std::string(missing.empty() ? "" : ", ") + "gl" #name;
  XMOGEN_GL_FUNCTIONS(XMOGEN_GL_LOAD)
#undef XMOGEN_GL_LOAD
  if (!missing.empty())
    throw std::runtime_error("the OpenGL context lacks " + missing + " (OpenGL 3.3 core needed)");
  return gl;
}

std::vector<std::string> drainGlErrors(const GlApi& gl) {
  std::vector<std::string> errors;
  // A lost context can report errors forever: stop after a handful.
  for (int i = 0; i < 16; ++i) {
    const GLenum e = gl.GetError();
    if (e == GL_NO_ERROR) break;
    switch (e) {
      case GL_INVALID_ENUM:
        errors.push_back("GL_INVALID_ENUM");
        break;
      case GL_INVALID_VALUE:
        errors.push_back("GL_INVALID_VALUE");
        break;
      case GL_INVALID_OPERATION:
        errors.push_back("GL_INVALID_OPERATION");
        break;
      case GL_INVALID_FRAMEBUFFER_OPERATION:
        errors.push_back("GL_INVALID_FRAMEBUFFER_OPERATION");
        break;
      case GL_OUT_OF_MEMORY:
        errors.push_back("GL_OUT_OF_MEMORY");
        break;
      default:
        errors.push_back("GL error 0x" + std::to_string(e));
        break;
    }
  }
  return errors;
}

void throwOnGlErrors(const GlApi& gl, const std::string& where) {
  const std::vector<std::string> errors = drainGlErrors(gl);
  if (errors.empty()) return;
  std::string text = "GL error after " + where + ":";
  for (const std::string& e : errors) text += " " + e;
  throw std::runtime_error(text);
}

}  // namespace xmogen::render
