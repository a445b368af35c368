// Thin wrapper over the OSMesa API, compiled apart because <GL/osmesa.h> pulls in <GL/gl.h>,
// which clashes with the <GL/glcorearb.h> that the rest of the viewer uses.
#pragma once

namespace fog::viewer::osmesa {

// A core-profile RGBA context with a 24-bit depth buffer, or nullptr.
void* create_context(int gl_major, int gl_minor);
void destroy_context(void* context);
// Binds `context` with `rgba` (width*height*4 bytes) as its window-system buffer.
bool make_current(void* context, void* rgba, int width, int height);
void* get_proc_address(const char* name);

}  // namespace fog::viewer::osmesa
