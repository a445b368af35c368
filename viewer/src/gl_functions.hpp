// The GL entry points the viewer uses, loaded per context through that context's own loader
// (OSMesaGetProcAddress, glfwGetProcAddress). Private to the viewer library: the only file that
// includes the GL API header, and no code calls a gl* symbol directly.
#pragma once

#include <GL/glcorearb.h>

#include <string>

#include "fog/core/result.hpp"

// X(type, name): calls are gl.name(...), loaded from "gl" #name.
#define FOG_GL_FUNCTIONS(X)                                      \
  X(PFNGLGETSTRINGPROC, GetString)                               \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                           \
  X(PFNGLGETERRORPROC, GetError)                                 \
  X(PFNGLENABLEPROC, Enable)                                     \
  X(PFNGLDISABLEPROC, Disable)                                   \
  X(PFNGLVIEWPORTPROC, Viewport)                                 \
  X(PFNGLSCISSORPROC, Scissor)                                   \
  X(PFNGLCLEARCOLORPROC, ClearColor)                             \
  X(PFNGLCLEARDEPTHPROC, ClearDepth)                             \
  X(PFNGLCLEARPROC, Clear)                                       \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                               \
  X(PFNGLDEPTHMASKPROC, DepthMask)                               \
  X(PFNGLCOLORMASKPROC, ColorMask)                               \
  X(PFNGLBLENDFUNCPROC, BlendFunc)                               \
  X(PFNGLCULLFACEPROC, CullFace)                                 \
  X(PFNGLREADPIXELSPROC, ReadPixels)                             \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                           \
  X(PFNGLFINISHPROC, Finish)                                     \
  X(PFNGLFLUSHPROC, Flush)                                       \
  X(PFNGLDRAWBUFFERPROC, DrawBuffer)                             \
  X(PFNGLDRAWBUFFERSPROC, DrawBuffers)                           \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                             \
  X(PFNGLCREATESHADERPROC, CreateShader)                         \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                         \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                       \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                           \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                 \
  X(PFNGLDELETESHADERPROC, DeleteShader)                         \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                       \
  X(PFNGLATTACHSHADERPROC, AttachShader)                         \
  X(PFNGLBINDATTRIBLOCATIONPROC, BindAttribLocation)             \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                           \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                         \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)               \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                       \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                             \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)             \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                               \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                               \
  X(PFNGLUNIFORM2FPROC, Uniform2f)                               \
  X(PFNGLUNIFORM2IPROC, Uniform2i)                               \
  X(PFNGLUNIFORM3FPROC, Uniform3f)                               \
  X(PFNGLUNIFORM4FPROC, Uniform4f)                               \
  X(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv)                 \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                 \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                             \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                       \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                             \
  X(PFNGLBUFFERDATAPROC, BufferData)                             \
  X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                       \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                   \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)             \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                   \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)   \
  X(PFNGLDISABLEVERTEXATTRIBARRAYPROC, DisableVertexAttribArray) \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)           \
  X(PFNGLVERTEXATTRIB3FPROC, VertexAttrib3f)                     \
  X(PFNGLVERTEXATTRIB4FPROC, VertexAttrib4f)                     \
  X(PFNGLVERTEXATTRIB2FPROC, VertexAttrib2f)                     \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                             \
  X(PFNGLMULTIDRAWARRAYSPROC, MultiDrawArrays)                   \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)                         \
  X(PFNGLGENTEXTURESPROC, GenTextures)                           \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                     \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                           \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                       \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                             \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                       \
  X(PFNGLGENERATEMIPMAPPROC, GenerateMipmap)                     \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                   \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)             \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                   \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)         \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)   \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)     \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                 \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)           \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                 \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)           \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                   \
  X(PFNGLCLEARBUFFERUIVPROC, ClearBufferuiv)

// OpenGL 4.3 entry points used where the context has them (null otherwise): late re-projection's
// compute-shader splat.
#define FOG_GL_OPTIONAL_FUNCTIONS(X)             \
  X(PFNGLDISPATCHCOMPUTEPROC, DispatchCompute)   \
  X(PFNGLBINDIMAGETEXTUREPROC, BindImageTexture) \
  X(PFNGLMEMORYBARRIERPROC, MemoryBarrier)

namespace fog::viewer {

struct GlFunctions {
#define FOG_GL_MEMBER(type, name) type name = nullptr;
  FOG_GL_FUNCTIONS(FOG_GL_MEMBER)
  FOG_GL_OPTIONAL_FUNCTIONS(FOG_GL_MEMBER)
#undef FOG_GL_MEMBER
  // The context is OpenGL 4.3 or later and every optional entry point loaded.
  bool has_compute = false;
};

using GlProcLoader = void* (*)(const char* name, void* user);
// Fills every entry through `loader`; an error lists the entry points the context lacks.
Result<GlFunctions> load_gl_functions(GlProcLoader loader, void* user, const std::string& backend);
// "<GL_RENDERER>, <GL_VERSION>" of the current context.
std::string describe_gl(const GlFunctions& gl);

}  // namespace fog::viewer
