#include "engine/render/gl_context.h"

#include <stdexcept>

// Mesa's OSMesa keeps the framebuffers OSMesaMakeCurrent creates in a global
// list that nothing frees (osmesa.c), so every process that renders ends with
// a few hundred bytes LeakSanitizer reports. Suppress exactly that library;
// this file is linked into every program that renders.
#if defined(__SANITIZE_ADDRESS__)
extern "C" const char* __lsan_default_suppressions() { return "leak:libOSMesa.so\n"; }
#endif

namespace ctcr::engine::render::detail {
namespace {
constexpr int kPlaceholderSize = 4;  // px; the real targets are framebuffer objects

const char* GlErrorName(GLenum e) {
  switch (e) {
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    default: return "unknown GL error";
  }
}
}  // namespace

GlContext::GlContext() {
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx_)
    throw std::runtime_error(
        "Renderer: OSMesaCreateContextAttribs could not create an OpenGL 3.3 core context "
        "(is Mesa's libOSMesa with llvmpipe installed?)");
  placeholder_.assign(kPlaceholderSize * kPlaceholderSize * 4, 0);
  MakeCurrent();
  bool missing = false;
  std::string missing_names;
#define CTCR_GL_LOAD(name)                                                          \
  gl_.name = reinterpret_cast<decltype(&::name)>(OSMesaGetProcAddress(#name));      \
  if (!gl_.name) { missing = true; missing_names += std::string(" ") + #name; }
  CTCR_GL_FUNCTIONS(CTCR_GL_LOAD)
#undef CTCR_GL_LOAD
  if (missing) {
    OSMesaDestroyContext(ctx_);
    ctx_ = nullptr;
    throw std::runtime_error("Renderer: OSMesa lacks GL entry points:" + missing_names);
  }
}

GlContext::~GlContext() {
  if (ctx_) OSMesaDestroyContext(ctx_);
}

void GlContext::MakeCurrent() {
  if (!OSMesaMakeCurrent(ctx_, placeholder_.data(), GL_UNSIGNED_BYTE, kPlaceholderSize,
                         kPlaceholderSize))
    throw std::runtime_error("Renderer: OSMesaMakeCurrent failed");
}

void GlContext::Check(const char* what) const {
  const GLenum e = gl_.glGetError();
  if (e != GL_NO_ERROR) {
    while (gl_.glGetError() != GL_NO_ERROR) {
    }
    throw std::runtime_error(std::string("Renderer: OpenGL error ") + GlErrorName(e) + " in " +
                             what);
  }
}

GLuint BuildProgram(const GlFunctions& gl, const char* name, const char* vs, const char* fs) {
  auto compile = [&](GLenum type, const char* src) {
    GLuint s = gl.glCreateShader(type);
    gl.glShaderSource(s, 1, &src, nullptr);
    gl.glCompileShader(s);
    GLint ok = 0;
    gl.glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[4096] = {0};
      gl.glGetShaderInfoLog(s, sizeof(log), nullptr, log);
      gl.glDeleteShader(s);
      throw std::runtime_error(std::string("Renderer: shader '") + name + "' (" +
                               (type == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                               ") failed to compile: " + log);
    }
    return s;
  };
  GLuint v = compile(GL_VERTEX_SHADER, vs);
  GLuint f = compile(GL_FRAGMENT_SHADER, fs);
  GLuint p = gl.glCreateProgram();
  gl.glAttachShader(p, v);
  gl.glAttachShader(p, f);
  gl.glLinkProgram(p);
  gl.glDeleteShader(v);
  gl.glDeleteShader(f);
  GLint ok = 0;
  gl.glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {0};
    gl.glGetProgramInfoLog(p, sizeof(log), nullptr, log);
    gl.glDeleteProgram(p);
    throw std::runtime_error(std::string("Renderer: program '") + name + "' failed to link: " + log);
  }
  return p;
}

}  // namespace ctcr::engine::render::detail
