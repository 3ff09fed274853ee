#pragma once
// Private to the renderer: an OSMesa core-profile context and the GL entry
// points it needs, all fetched through OSMesaGetProcAddress (libGL is never
// linked). Not part of the public API; include only from engine/render/*.cpp.

#define GL_GLEXT_PROTOTYPES 1  // declarations only, for decltype below; never called directly
#include <GL/osmesa.h>
#include <GL/glext.h>

#include <string>
#include <vector>

namespace ctcr::engine::render::detail {

#define CTCR_GL_FUNCTIONS(X)                                                                    \
  X(glGetError) X(glGetString) X(glFrontFace) X(glCullFace) X(glBlitFramebuffer) X(glGetIntegerv) X(glEnable) X(glDisable) X(glViewport) X(glScissor)        \
  X(glClear) X(glClearColor) X(glDepthFunc) X(glDepthMask) X(glFinish) X(glPixelStorei)       \
  X(glReadPixels) X(glReadBuffer) X(glGenTextures) X(glDeleteTextures) X(glBindTexture)       \
  X(glTexImage2D) X(glTexParameteri) X(glActiveTexture) X(glDrawArrays) X(glDrawElements)     \
  X(glGenFramebuffers) X(glDeleteFramebuffers) X(glBindFramebuffer)                            \
  X(glFramebufferTexture2D) X(glCheckFramebufferStatus) X(glDrawBuffers) X(glClearBufferfv)   \
  X(glClearBufferuiv) X(glGenVertexArrays) X(glDeleteVertexArrays) X(glBindVertexArray)       \
  X(glGenBuffers) X(glDeleteBuffers) X(glBindBuffer) X(glBufferData)                          \
  X(glVertexAttribPointer) X(glEnableVertexAttribArray) X(glDisableVertexAttribArray)         \
  X(glVertexAttrib1f) X(glVertexAttrib3f) X(glVertexAttribDivisor)                             \
  X(glDrawArraysInstanced) X(glCreateShader) X(glShaderSource) X(glCompileShader)             \
  X(glGetShaderiv) X(glGetShaderInfoLog) X(glDeleteShader) X(glCreateProgram)                 \
  X(glAttachShader) X(glLinkProgram) X(glGetProgramiv) X(glGetProgramInfoLog)                 \
  X(glDeleteProgram) X(glUseProgram) X(glGetUniformLocation) X(glUniform1i) X(glUniform1f)    \
  X(glUniform2f) X(glUniform2i) X(glUniform3f) X(glUniform4f) X(glUniformMatrix4fv) X(glBindFragDataLocation)

/// GL entry points of the current context.
struct GlFunctions {
#define CTCR_GL_MEMBER(name) decltype(&::name) name = nullptr;
  CTCR_GL_FUNCTIONS(CTCR_GL_MEMBER)
#undef CTCR_GL_MEMBER
};

/// An OSMesa 3.3 core context. Drawing goes to framebuffer objects; the
/// context's own buffer is a tiny placeholder.
class GlContext {
 public:
  /// @throws std::runtime_error with the reason if OSMesa fails.
  GlContext();
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  /// @throws std::runtime_error if OSMesaMakeCurrent fails.
  void MakeCurrent();
  const GlFunctions& gl() const { return gl_; }
  /// Throws std::runtime_error naming `what` if GL reported an error.
  void Check(const char* what) const;

 private:
  OSMesaContext ctx_ = nullptr;
  std::vector<unsigned char> placeholder_;
  GlFunctions gl_;
};

/// Compiles and links a program. @throws std::runtime_error with the log.
GLuint BuildProgram(const GlFunctions& gl, const char* name, const char* vs, const char* fs);

}  // namespace ctcr::engine::render::detail
