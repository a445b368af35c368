#include "gl_functions.hpp"

#include <cstring>

namespace fog::viewer {

Result<GlFunctions> load_gl_functions(GlProcLoader loader, void* user, const std::string& backend) {
  GlFunctions gl;
  std::string missing;
#define FOG_GL_LOAD(type, name)                               \
  gl.name = reinterpret_cast<type>(loader("gl" #name, user)); \
  if (!gl.name) missing += (missing.empty() ? "gl" : ", gl") + std::string(#name);
  FOG_GL_FUNCTIONS(FOG_GL_LOAD)
#undef FOG_GL_LOAD
  if (!missing.empty()) return Error(backend + ": OpenGL entry points missing: " + missing);
  bool optional_loaded = true;
#define FOG_GL_LOAD_OPTIONAL(type, name)                      \
  gl.name = reinterpret_cast<type>(loader("gl" #name, user)); \
  optional_loaded = optional_loaded && gl.name;
  FOG_GL_OPTIONAL_FUNCTIONS(FOG_GL_LOAD_OPTIONAL)
#undef FOG_GL_LOAD_OPTIONAL
  // A loader may hand out entry points the context does not support: the version decides.
  GLint major = 0, minor = 0;
  gl.GetIntegerv(GL_MAJOR_VERSION, &major);
  gl.GetIntegerv(GL_MINOR_VERSION, &minor);
  gl.has_compute = optional_loaded && (major > 4 || (major == 4 && minor >= 3));
  return gl;
}

std::string describe_gl(const GlFunctions& gl) {
  auto str = [&](GLenum name) {
    const auto* s = reinterpret_cast<const char*>(gl.GetString(name));
    return std::string(s ? s : "?");
  };
  return str(GL_RENDERER) + ", " + str(GL_VERSION);
}

}  // namespace fog::viewer
