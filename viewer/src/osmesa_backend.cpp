#include "osmesa_backend.hpp"

#include <GL/osmesa.h>

namespace fog::viewer::osmesa {

void* create_context(int gl_major, int gl_minor) {
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         gl_major,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         gl_minor,
                         0};
  return OSMesaCreateContextAttribs(attribs, nullptr);
}

void destroy_context(void* context) { OSMesaDestroyContext(static_cast<OSMesaContext>(context)); }

bool make_current(void* context, void* rgba, int width, int height) {
  return OSMesaMakeCurrent(static_cast<OSMesaContext>(context), rgba, GL_UNSIGNED_BYTE, width, height);
}

void* get_proc_address(const char* name) { return reinterpret_cast<void*>(OSMesaGetProcAddress(name)); }

}  // namespace fog::viewer::osmesa
