#include "engine/render/renderer.h"

#include "engine/render/gl_context.h"
#include "engine/render/liquid_cull.h"
#include "engine/render/sensor_noise.h"
#include "engine/render/shaders.h"
#include "engine/render/tube_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>

namespace ctcr::engine::render {
namespace {

using detail::GlFunctions;
using Mat4f = Eigen::Matrix<float, 4, 4, Eigen::ColMajor>;

constexpr double kMmToM = 1e-3;

std::string ValidateConfig(const RenderConfig& c) {
  if (std::string err = c.Check(); !err.empty()) return err;
  if (c.tube_sides < 3) return "tube_sides = " + std::to_string(c.tube_sides) + " must be >= 3";
  if (!(c.liquid_radius_scale > 0.0)) return "liquid_radius_scale must be > 0";
  return "";
}

/// Clip coordinates of a camera-frame point (OpenCV) such that image pixel
/// (u, v) lands on window pixel (u, v) (row v counted from the first row
/// glReadPixels returns).
Mat4f ClipFromCamera(const CameraIntrinsics& k, double n, double f) {
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 * k.fx / k.width;
  P(0, 2) = 2.0 * (k.cx + 0.5) / k.width - 1.0;
  P(1, 1) = 2.0 * k.fy / k.height;
  P(1, 2) = 2.0 * (k.cy + 0.5) / k.height - 1.0;
  P(2, 2) = (f + n) / (f - n);
  P(2, 3) = -2.0 * f * n / (f - n);
  P(3, 2) = 1.0;
  return P.cast<float>();
}

Mat4f ToGl(const Eigen::Isometry3d& X) { return X.matrix().cast<float>(); }

void Rgb(const GlFunctions& gl, GLint loc, const std::array<double, 3>& c) {
  gl.glUniform3f(loc, static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
}

/// +1 if the mesh is closed and consistently oriented with faces counter-
/// clockwise seen from outside (every directed edge once, its reverse once,
/// positive volume), -1 if so but facing inward, 0 otherwise (open, non-
/// manifold, degenerate, or vertices split along edges).
int ClosedOrientation(const TriMesh& m) {
  if (m.triangles.empty()) return 0;
  std::vector<std::uint64_t> edges;
  edges.reserve(3 * m.triangles.size());
  double volume6 = 0.0;
  for (const auto& t : m.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) return 0;
    for (int e = 0; e < 3; ++e)
      edges.push_back(std::uint64_t{t[e]} << 32 | t[(e + 1) % 3]);
    const Eigen::Vector3d a = m.vertices_M[t[0]].cast<double>(), b = m.vertices_M[t[1]].cast<double>(),
                          c = m.vertices_M[t[2]].cast<double>();
    volume6 += a.dot(b.cross(c));
  }
  std::sort(edges.begin(), edges.end());
  if (std::adjacent_find(edges.begin(), edges.end()) != edges.end()) return 0;
  for (std::uint64_t e : edges)
    if (!std::binary_search(edges.begin(), edges.end(), (e << 32) | (e >> 32))) return 0;
  return volume6 > 0.0 ? 1 : (volume6 < 0.0 ? -1 : 0);
}

struct GpuMesh {
  GLuint vao = 0, vbo = 0, ebo = 0;
  GLsizei index_count = 0;
  bool has_normals = false;
  int orientation = 0;  ///< ClosedOrientation: back faces of a closed mesh can be culled
  Eigen::AlignedBox3d box_M;  ///< bounds of the vertices, m
  std::shared_ptr<const TriMesh> keep;  // holds the key alive, so no pointer reuse
  bool used = false;
};

/// What the meshes' pass drew, to reuse its targets when a frame repeats it
/// (a fixed camera on a static phantom: every frame of most trials).
struct MeshPassKey {
  std::vector<MeshInstance> meshes;  ///< holds the meshes alive: no pointer reuse
  Eigen::Matrix4d X_C_W = Eigen::Matrix4d::Zero();
  CameraIntrinsics k;
};

}  // namespace

struct Renderer::Impl {
  RenderConfig config;
  detail::GlContext ctx;
  GLuint prog_surface = 0, prog_impostor = 0, prog_smooth = 0, prog_composite = 0;
  GLuint vao_empty = 0, vao_impostor = 0, vbo_centres = 0;
  GLuint vao_tube = 0, vbo_tube = 0, ebo_tube = 0;
  int width = 0, height = 0;
  GLint max_size = 0;
  // Framebuffers: scene (solids, then the liquid composited in), liquid (sprites), smoothing.
  GLuint fbo_scene = 0, fbo_liquid = 0, fbo_smooth[2] = {0, 0};
  GLuint tex_scene_rgb = 0, tex_scene_z = 0, tex_scene_label = 0, tex_scene_depth = 0;
  GLuint tex_liquid_z = 0, tex_liquid_depth = 0, tex_smooth[2] = {0, 0};
  // The meshes' pass of the last frame that drew one (see MeshPassKey).
  GLuint fbo_meshes = 0;
  GLuint tex_meshes_rgb = 0, tex_meshes_z = 0, tex_meshes_label = 0, tex_meshes_depth = 0;
  std::map<const TriMesh*, GpuMesh> meshes;
  detail::TubeMesh tube_mesh;  // reused buffer
  detail::LiquidCuller culler;  // reused buffers
  MeshPassKey mesh_pass;
  bool mesh_pass_valid = false;
  std::vector<detail::LiquidCullInput> cull_in;
  std::vector<std::vector<Eigen::Vector3f>> drawn_p_W;  // per liquid: the particles drawn
  GLint max_point_size = 1;

  explicit Impl(const RenderConfig& c) : config(c) {
    const GlFunctions& gl = ctx.gl();
    prog_surface = detail::BuildProgram(gl, "surface", detail::kSurfaceVs, detail::kSurfaceFs);
    prog_impostor = detail::BuildProgram(gl, "impostor", detail::kImpostorVs, detail::kImpostorFs);
    prog_smooth = detail::BuildProgram(gl, "smooth", detail::kFullscreenVs, detail::kSmoothFs);
    prog_composite =
        detail::BuildProgram(gl, "composite", detail::kFullscreenVs, detail::kCompositeFs);
    GLint tex_max = 0, rb_max = 0, vp[2] = {0, 0};
    gl.glGetIntegerv(GL_MAX_TEXTURE_SIZE, &tex_max);
    gl.glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &rb_max);
    gl.glGetIntegerv(GL_MAX_VIEWPORT_DIMS, vp);
    max_size = std::min({tex_max, rb_max, vp[0], vp[1]});
    GLint point_range[2] = {1, 1};
    gl.glGetIntegerv(GL_POINT_SIZE_RANGE, point_range);
    max_point_size = std::max(1, point_range[1]);

    gl.glGenVertexArrays(1, &vao_empty);
    // Liquid point sprites: one centre per vertex.
    gl.glGenVertexArrays(1, &vao_impostor);
    gl.glBindVertexArray(vao_impostor);
    gl.glGenBuffers(1, &vbo_centres);
    gl.glBindBuffer(GL_ARRAY_BUFFER, vbo_centres);
    gl.glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
    gl.glEnableVertexAttribArray(1);
    // Tubes: interleaved position, normal, arc length.
    gl.glGenVertexArrays(1, &vao_tube);
    gl.glBindVertexArray(vao_tube);
    gl.glGenBuffers(1, &vbo_tube);
    gl.glGenBuffers(1, &ebo_tube);
    gl.glBindBuffer(GL_ARRAY_BUFFER, vbo_tube);
    gl.glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_tube);
    const GLsizei stride = detail::TubeMesh::kFloatsPerVertex * sizeof(float);
    gl.glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
    gl.glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                             reinterpret_cast<void*>(3 * sizeof(float)));
    gl.glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, stride,
                             reinterpret_cast<void*>(6 * sizeof(float)));
    for (GLuint a = 0; a < 3; ++a) gl.glEnableVertexAttribArray(a);
    gl.glBindVertexArray(0);
    ctx.Check("renderer set-up");
  }

  ~Impl() {
    try {
      ctx.MakeCurrent();
    } catch (...) {
      return;  // the context goes with ctx anyway
    }
    const GlFunctions& gl = ctx.gl();
    ReleaseTargets();
    for (auto& [key, m] : meshes) ReleaseMesh(m);
    for (GLuint p : {prog_surface, prog_impostor, prog_smooth, prog_composite}) gl.glDeleteProgram(p);
    GLuint vaos[] = {vao_empty, vao_impostor, vao_tube};
    gl.glDeleteVertexArrays(3, vaos);
    GLuint bufs[] = {vbo_centres, vbo_tube, ebo_tube};
    gl.glDeleteBuffers(3, bufs);
  }

  void ReleaseMesh(GpuMesh& m) {
    const GlFunctions& gl = ctx.gl();
    gl.glDeleteVertexArrays(1, &m.vao);
    GLuint b[] = {m.vbo, m.ebo};
    gl.glDeleteBuffers(2, b);
  }

  void ReleaseTargets() {
    if (width == 0) return;
    const GlFunctions& gl = ctx.gl();
    GLuint fbos[] = {fbo_scene, fbo_liquid, fbo_smooth[0], fbo_smooth[1], fbo_meshes};
    gl.glDeleteFramebuffers(5, fbos);
    GLuint texs[] = {tex_scene_rgb,  tex_scene_z,      tex_scene_label, tex_scene_depth,
                     tex_liquid_z,   tex_liquid_depth, tex_smooth[0],   tex_smooth[1],
                     tex_meshes_rgb, tex_meshes_z,     tex_meshes_label, tex_meshes_depth};
    gl.glDeleteTextures(12, texs);
    mesh_pass_valid = false;
    mesh_pass = MeshPassKey{};
    width = height = 0;
  }

  GLuint MakeTexture(GLint internal, GLenum format, GLenum type, int w, int h) {
    const GlFunctions& gl = ctx.gl();
    GLuint t = 0;
    gl.glGenTextures(1, &t);
    gl.glBindTexture(GL_TEXTURE_2D, t);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.glTexImage2D(GL_TEXTURE_2D, 0, internal, w, h, 0, format, type, nullptr);
    return t;
  }

  GLuint MakeFbo(std::initializer_list<GLuint> colour, GLuint depth, const char* name) {
    const GlFunctions& gl = ctx.gl();
    GLuint fbo = 0;
    gl.glGenFramebuffers(1, &fbo);
    gl.glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    GLenum bufs[4];
    GLsizei n = 0;
    for (GLuint t : colour) {
      gl.glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + n, GL_TEXTURE_2D, t, 0);
      bufs[n] = GL_COLOR_ATTACHMENT0 + n;
      ++n;
    }
    if (depth) gl.glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth, 0);
    gl.glDrawBuffers(n, bufs);
    const GLenum status = gl.glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error(std::string("Renderer: framebuffer '") + name +
                               "' is incomplete (status 0x" + [&] {
                                 char b[16];
                                 std::snprintf(b, sizeof(b), "%x", status);
                                 return std::string(b);
                               }() + ")");
    return fbo;
  }

  void EnsureTargets(int w, int h) {
    if (w == width && h == height) return;
    ReleaseTargets();
    const GlFunctions& gl = ctx.gl();
    tex_scene_rgb = MakeTexture(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, w, h);
    tex_scene_z = MakeTexture(GL_R32F, GL_RED, GL_FLOAT, w, h);
    tex_scene_label = MakeTexture(GL_R8, GL_RED, GL_UNSIGNED_BYTE, w, h);
    tex_scene_depth = MakeTexture(GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT, w, h);
    tex_liquid_z = MakeTexture(GL_R32F, GL_RED, GL_FLOAT, w, h);
    tex_liquid_depth = MakeTexture(GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT, w, h);
    for (auto& t : tex_smooth) t = MakeTexture(GL_R32F, GL_RED, GL_FLOAT, w, h);
    tex_meshes_rgb = MakeTexture(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, w, h);
    tex_meshes_z = MakeTexture(GL_R32F, GL_RED, GL_FLOAT, w, h);
    tex_meshes_label = MakeTexture(GL_R8, GL_RED, GL_UNSIGNED_BYTE, w, h);
    tex_meshes_depth = MakeTexture(GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT, w, h);
    width = w;  // from here ReleaseTargets frees them if a check below throws
    height = h;
    ctx.Check(("allocating " + std::to_string(w) + "x" + std::to_string(h) + " render targets").c_str());
    fbo_scene = MakeFbo({tex_scene_rgb, tex_scene_z, tex_scene_label}, tex_scene_depth, "scene");
    fbo_liquid = MakeFbo({tex_liquid_z}, tex_liquid_depth, "liquid");
    fbo_smooth[0] = MakeFbo({tex_smooth[0]}, 0, "smooth0");
    fbo_smooth[1] = MakeFbo({tex_smooth[1]}, 0, "smooth1");
    fbo_meshes = MakeFbo({tex_meshes_rgb, tex_meshes_z, tex_meshes_label}, tex_meshes_depth, "meshes");
    gl.glBindFramebuffer(GL_FRAMEBUFFER, 0);
    ctx.Check("creating framebuffers");
  }

  GpuMesh& Upload(const std::shared_ptr<const TriMesh>& mesh) {
    auto it = meshes.find(mesh.get());
    if (it != meshes.end()) return it->second;
    const TriMesh& m = *mesh;
    const std::size_t nv = m.vertices_M.size();
    const bool normals = !m.normals_M.empty();
    if (normals && m.normals_M.size() != nv)
      throw std::invalid_argument("RenderScene.meshes: normals_M has " +
                                  std::to_string(m.normals_M.size()) + " entries for " +
                                  std::to_string(nv) + " vertices (give one per vertex or none)");
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      for (std::uint32_t i : m.triangles[t])
        if (i >= nv)
          throw std::invalid_argument("RenderScene.meshes: triangle " + std::to_string(t) +
                                      " indexes vertex " + std::to_string(i) + " of " +
                                      std::to_string(nv));
    const GlFunctions& gl = ctx.gl();
    GpuMesh g;
    g.keep = mesh;
    g.has_normals = normals;
    g.orientation = ClosedOrientation(m);
    for (const Eigen::Vector3f& p : m.vertices_M) g.box_M.extend(p.cast<double>());
    g.index_count = static_cast<GLsizei>(3 * m.triangles.size());
    std::vector<float> buf;
    buf.reserve(nv * 6);
    for (std::size_t i = 0; i < nv; ++i) {
      const Eigen::Vector3f& p = m.vertices_M[i];
      const Eigen::Vector3f n = normals ? m.normals_M[i] : Eigen::Vector3f::Zero();
      buf.insert(buf.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z()});
    }
    gl.glGenVertexArrays(1, &g.vao);
    gl.glBindVertexArray(g.vao);
    gl.glGenBuffers(1, &g.vbo);
    gl.glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
    gl.glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(buf.size() * sizeof(float)),
                    buf.data(), GL_STATIC_DRAW);
    gl.glGenBuffers(1, &g.ebo);
    gl.glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ebo);
    gl.glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                    static_cast<GLsizeiptr>(m.triangles.size() * 3 * sizeof(std::uint32_t)),
                    m.triangles.data(), GL_STATIC_DRAW);
    gl.glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    gl.glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                             reinterpret_cast<void*>(3 * sizeof(float)));
    gl.glEnableVertexAttribArray(0);
    gl.glEnableVertexAttribArray(1);
    gl.glBindVertexArray(0);
    ctx.Check("uploading a mesh");
    return meshes.emplace(mesh.get(), std::move(g)).first->second;
  }

  GLint U(GLuint prog, const char* name) const { return ctx.gl().glGetUniformLocation(prog, name); }

  void SetMaterial(GLuint prog, const std::array<double, 3>& rgb, double amb, double diff,
                   double spec, double shin) {
    const GlFunctions& gl = ctx.gl();
    Rgb(gl, U(prog, "u_rgb"), rgb);
    gl.glUniform4f(U(prog, "u_mat"), static_cast<float>(amb), static_cast<float>(diff),
                   static_cast<float>(spec), static_cast<float>(shin));
  }

  void SetLight(GLuint prog) {
    const auto& l = config.light_dir_camera;
    const Eigen::Vector3f L = Eigen::Vector3d(l[0], l[1], l[2]).normalized().cast<float>();
    ctx.gl().glUniform3f(U(prog, "u_light"), L.x(), L.y(), L.z());
  }

  static bool SameMaterial(const Material& a, const Material& b) {
    return a.rgb == b.rgb && a.ambient == b.ambient && a.diffuse == b.diffuse &&
           a.specular == b.specular && a.shininess == b.shininess;
  }

  bool MeshPassRepeats(const RenderScene& scene, const Eigen::Isometry3d& X_C_W,
                       const CameraIntrinsics& k) const {
    if (!mesh_pass_valid || mesh_pass.meshes.size() != scene.meshes.size()) return false;
    const CameraIntrinsics& c = mesh_pass.k;
    if (c.width != k.width || c.height != k.height || c.fx != k.fx || c.fy != k.fy ||
        c.cx != k.cx || c.cy != k.cy || mesh_pass.X_C_W != X_C_W.matrix())
      return false;
    for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
      const MeshInstance& a = mesh_pass.meshes[i];
      const MeshInstance& b = scene.meshes[i];
      if (a.mesh != b.mesh || a.X_W_mesh.matrix() != b.X_W_mesh.matrix() || a.label != b.label ||
          a.use_material != b.use_material || (a.use_material && !SameMaterial(a.material, b.material)))
        return false;
    }
    return true;
  }

  /// Copies the three colour targets and the depth of one framebuffer to
  /// another (same formats and size: an exact copy).
  void CopyTargets(GLuint from, GLuint to) {
    const GlFunctions& gl = ctx.gl();
    gl.glBindFramebuffer(GL_READ_FRAMEBUFFER, from);
    gl.glBindFramebuffer(GL_DRAW_FRAMEBUFFER, to);
    const GLenum all[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    for (GLenum buf : all) {
      gl.glReadBuffer(buf);
      gl.glDrawBuffers(1, &buf);
      gl.glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    gl.glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_DEPTH_BUFFER_BIT, GL_NEAREST);
    gl.glDrawBuffers(3, all);
    gl.glBindFramebuffer(GL_FRAMEBUFFER, fbo_scene);
  }

  /// Front-face winding for culling the back faces of `g` placed at X_C_M,
  /// or 0 where they may show. The back faces of a closed mesh hide behind
  /// its front faces for any eye outside the mesh, unless the near plane
  /// cuts the mesh open: so only for an eye farther from the mesh's box than
  /// the near plane's corners (then nothing changes but the work, except a
  /// tie exactly on a silhouette edge). Window y runs along image rows, a
  /// mirror of the camera's view: faces counter-clockwise from outside come
  /// out clockwise in window coordinates.
  GLenum FrontFace(const GpuMesh& g, const Eigen::Isometry3d& X_C_M, const CameraIntrinsics& k) const {
    if (!config.cull_closed_back_faces || g.orientation == 0 || g.box_M.isEmpty()) return 0;
    const double tx = 0.5 * k.width / k.fx + 1.0, ty = 0.5 * k.height / k.fy + 1.0;
    const double near_reach = config.near_m * std::sqrt(1.0 + tx * tx + ty * ty);
    const Eigen::Vector3d p_M_eye = X_C_M.inverse().translation();
    if (g.box_M.exteriorDistance(p_M_eye) <= 2.0 * near_reach) return 0;
    const bool mirrored = X_C_M.linear().determinant() < 0.0;
    return (g.orientation > 0) != mirrored ? GL_CW : GL_CCW;
  }

  /// Draws the meshes and/or the tubes (the tubes after the meshes).
  void DrawSolids(const RenderScene& scene, const Eigen::Isometry3d& X_C_W, const Mat4f& clip,
                  const CameraIntrinsics& k, bool meshes, bool tubes) {
    const GlFunctions& gl = ctx.gl();
    const RenderConfig& c = config;
    gl.glUseProgram(prog_surface);
    gl.glUniformMatrix4fv(U(prog_surface, "u_clip_from_cam"), 1, GL_FALSE, clip.data());
    SetLight(prog_surface);
    const GLint loc_model = U(prog_surface, "u_cam_from_model");
    const GLint loc_label = U(prog_surface, "u_label");
    const GLint loc_rings = U(prog_surface, "u_rings");
    for (const MeshInstance& inst : meshes ? scene.meshes : std::vector<MeshInstance>{}) {
      if (!inst.mesh) throw std::invalid_argument("RenderScene.meshes: a MeshInstance has no mesh");
      if (!inst.X_W_mesh.matrix().allFinite())
        throw std::invalid_argument("RenderScene.meshes: X_W_mesh is not finite");
      GpuMesh& g = Upload(inst.mesh);
      g.used = true;
      if (g.index_count == 0) continue;
      const Mat4f M = ToGl(X_C_W * inst.X_W_mesh);
      gl.glUniformMatrix4fv(loc_model, 1, GL_FALSE, M.data());
      gl.glUniform1i(loc_label, static_cast<int>(inst.label));
      gl.glUniform1i(loc_rings, 0);
      if (inst.use_material) {
        const Material& m = inst.material;
        SetMaterial(prog_surface, {m.rgb[0], m.rgb[1], m.rgb[2]}, m.ambient, m.diffuse, m.specular,
                    m.shininess);
      } else if (inst.label == Label::kTube) {
        SetMaterial(prog_surface, c.tube_rgb, 0.2, 0.6, c.tube_specular, c.tube_shininess);
      } else if (inst.label == Label::kGreenMarker) {
        SetMaterial(prog_surface, c.green_rgb, 0.3, 0.7, 0.3, 30.0);
      } else if (inst.label == Label::kYellowMarker) {
        SetMaterial(prog_surface, c.yellow_rgb, 0.3, 0.7, 0.3, 30.0);
      } else if (inst.label == Label::kLiquid) {
        SetMaterial(prog_surface, c.liquid_rgb, 0.25, 0.75, c.liquid_specular, c.liquid_shininess);
      } else {
        SetMaterial(prog_surface, c.phantom_rgb, 0.3, 0.7, 0.08, 12.0);
      }
      gl.glBindVertexArray(g.vao);
      const GLenum front = FrontFace(g, X_C_W * inst.X_W_mesh, k);
      if (front != 0) {
        gl.glEnable(GL_CULL_FACE);
        gl.glCullFace(GL_BACK);
        gl.glFrontFace(front);
      }
      gl.glDrawElements(GL_TRIANGLES, g.index_count, GL_UNSIGNED_INT, nullptr);
      gl.glDisable(GL_CULL_FACE);
    }

    // Tubes, one draw per body so each can switch its markers on or off.
    if (!tubes || scene.tubes.empty()) return;
    const Mat4f V = ToGl(X_C_W);
    gl.glUniformMatrix4fv(loc_model, 1, GL_FALSE, V.data());
    gl.glUniform1i(loc_label, static_cast<int>(Label::kTube));
    SetMaterial(prog_surface, c.tube_rgb, 0.2, 0.6, c.tube_specular, c.tube_shininess);
    const double g0 = c.green_ring_offset_mm * kMmToM;
    const double g1 = g0 + c.green_ring_width_mm * kMmToM;
    const double y0 = g1 + c.ring_gap_mm * kMmToM;
    const double y1 = y0 + c.yellow_ring_width_mm * kMmToM;
    // An empty ring (width 0) must paint nothing: an inverted interval does that.
    gl.glUniform4f(U(prog_surface, "u_ring_s"), static_cast<float>(g0),
                   static_cast<float>(c.green_ring_width_mm > 0 ? g1 : -1.0),
                   static_cast<float>(y0), static_cast<float>(c.yellow_ring_width_mm > 0 ? y1 : -1.0));
    Rgb(gl, U(prog_surface, "u_green"), c.green_rgb);
    Rgb(gl, U(prog_surface, "u_yellow"), c.yellow_rgb);
    gl.glUniform4f(U(prog_surface, "u_paint"), 0.3f, 0.7f, 0.3f, 30.0f);
    gl.glBindVertexArray(vao_tube);
    for (const TubeBody& body : scene.tubes) {
      tube_mesh.vertices.clear();
      tube_mesh.indices.clear();
      detail::AppendTubeMesh(body, c.tube_sides, tube_mesh);
      if (tube_mesh.indices.empty()) continue;
      gl.glBindBuffer(GL_ARRAY_BUFFER, vbo_tube);
      gl.glBufferData(GL_ARRAY_BUFFER,
                      static_cast<GLsizeiptr>(tube_mesh.vertices.size() * sizeof(float)),
                      tube_mesh.vertices.data(), GL_STREAM_DRAW);
      gl.glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                      static_cast<GLsizeiptr>(tube_mesh.indices.size() * sizeof(std::uint32_t)),
                      tube_mesh.indices.data(), GL_STREAM_DRAW);
      gl.glUniform1i(loc_rings, body.draw_markers ? 1 : 0);
      gl.glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(tube_mesh.indices.size()),
                        GL_UNSIGNED_INT, nullptr);
    }
  }

  /// Pixel box that holds every drawn sphere (inclusive), for scissoring.
  struct Box {
    int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  };

  /// Returns the largest drawn radius (m), 0 if no particle was drawn.
  double DrawLiquid(const RenderScene& scene, const CameraIntrinsics& k, const Eigen::Isometry3d& X_C_W,
                    const Mat4f& clip, Box& box) {
    const GlFunctions& gl = ctx.gl();
    double max_r = 0.0;
    box = Box{};
    gl.glUseProgram(prog_impostor);
    gl.glUniformMatrix4fv(U(prog_impostor, "u_clip_from_cam"), 1, GL_FALSE, clip.data());
    const Mat4f V = ToGl(X_C_W);
    gl.glUniformMatrix4fv(U(prog_impostor, "u_cam_from_world"), 1, GL_FALSE, V.data());
    const double n = config.near_m, f = config.far_m;
    gl.glUniform2f(U(prog_impostor, "u_depth_ab"), static_cast<float>((f + n) / (f - n)),
                   static_cast<float>(-2.0 * f * n / (f - n)));
    gl.glUniform2f(U(prog_impostor, "u_f"), static_cast<float>(k.fx), static_cast<float>(k.fy));
    gl.glUniform4f(U(prog_impostor, "u_k"), static_cast<float>(k.fx), static_cast<float>(k.fy),
                   static_cast<float>(k.cx), static_cast<float>(k.cy));
    gl.glEnable(GL_PROGRAM_POINT_SIZE);
    gl.glBindVertexArray(vao_impostor);
    for (const LiquidParticles& liq : scene.liquids)
      if (!liq.p_W.empty() && (!(liq.radius_m > 0.0f) || !std::isfinite(liq.radius_m)))
        throw std::invalid_argument("RenderScene.liquids: radius_m = " +
                                    std::to_string(liq.radius_m) + " must be > 0");
    if (config.liquid_cull_hidden) {
      cull_in.clear();
      for (const LiquidParticles& liq : scene.liquids)
        cull_in.push_back({&liq.p_W, liq.radius_m * config.liquid_radius_scale});
      detail::LiquidCullView view;
      view.k = k;
      view.X_C_W = X_C_W;
      view.near_m = config.near_m;
      view.far_m = config.far_m;
      view.max_point_size_px = max_point_size;
      culler.Cull(cull_in, view, drawn_p_W);
    }
    for (std::size_t s = 0; s < scene.liquids.size(); ++s) {
      const LiquidParticles& liq = scene.liquids[s];
      if (liq.p_W.empty()) continue;
      const double r = liq.radius_m * config.liquid_radius_scale;
      max_r = std::max(max_r, r);
      const std::vector<Eigen::Vector3f>& drawn = config.liquid_cull_hidden ? drawn_p_W[s] : liq.p_W;
      if (drawn.empty()) continue;
      const Eigen::Matrix3f R = X_C_W.linear().cast<float>();
      const Eigen::Vector3f t = X_C_W.translation().cast<float>();
      const float f = static_cast<float>(std::max(k.fx, k.fy)), rf = static_cast<float>(r);
      for (const Eigen::Vector3f& p_W : drawn) {
        const Eigen::Vector3f c = R * p_W + t;
        if (!c.allFinite())
          throw std::invalid_argument("RenderScene.liquids: a particle position is not finite");
        if (c.z() <= rf) continue;  // not drawn (see the vertex shader)
        const float zr = c.z() - rf;
        const float ext = f * rf * (1.0f + c.head<2>().norm() / zr) / zr + 2.0f;
        const float u = static_cast<float>(k.fx) * c.x() / c.z() + static_cast<float>(k.cx);
        const float v = static_cast<float>(k.fy) * c.y() / c.z() + static_cast<float>(k.cy);
        // Clamped to just beyond the image before the cast (a far sprite's
        // coordinates may exceed int's range).
        const float wx = k.width + 1.0f, hy = k.height + 1.0f;
        box.x0 = std::min(box.x0, static_cast<int>(std::floor(std::clamp(u - ext, -1.0f, wx))));
        box.y0 = std::min(box.y0, static_cast<int>(std::floor(std::clamp(v - ext, -1.0f, hy))));
        box.x1 = std::max(box.x1, static_cast<int>(std::ceil(std::clamp(u + ext, -1.0f, wx))));
        box.y1 = std::max(box.y1, static_cast<int>(std::ceil(std::clamp(v + ext, -1.0f, hy))));
      }
      gl.glUniform1f(U(prog_impostor, "u_radius"), static_cast<float>(r));
      gl.glBindBuffer(GL_ARRAY_BUFFER, vbo_centres);
      gl.glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(drawn.size() * 3 * sizeof(float)),
                      drawn.data(), GL_STREAM_DRAW);
      gl.glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(drawn.size()));
    }
    return max_r;
  }

  void BindTex(int unit, GLuint tex, GLuint prog, const char* name) {
    const GlFunctions& gl = ctx.gl();
    gl.glActiveTexture(GL_TEXTURE0 + unit);
    gl.glBindTexture(GL_TEXTURE_2D, tex);
    gl.glUniform1i(U(prog, name), unit);
  }

  void Render(const RenderScene& scene, const CameraIntrinsics& k,
              const Eigen::Isometry3d& X_W_camera, const RenderRequest& request, RenderOutput& out) {
    if (k.width <= 0 || k.height <= 0)
      throw std::invalid_argument("Renderer: intrinsics width x height = " + std::to_string(k.width) +
                                  "x" + std::to_string(k.height) + " must be positive");
    if (!(k.fx > 0.0) || !(k.fy > 0.0) || !std::isfinite(k.fx) || !std::isfinite(k.fy) ||
        !std::isfinite(k.cx) || !std::isfinite(k.cy))
      throw std::invalid_argument("Renderer: intrinsics fx, fy must be > 0 and fx, fy, cx, cy finite");
    if (!X_W_camera.matrix().allFinite())
      throw std::invalid_argument("Renderer: X_W_camera is not finite");
    if (k.width > max_size || k.height > max_size)
      throw std::runtime_error("Renderer: image size " + std::to_string(k.width) + "x" +
                               std::to_string(k.height) + " exceeds the OpenGL driver's limit of " +
                               std::to_string(max_size) + " px per side");
    ctx.MakeCurrent();
    const GlFunctions& gl = ctx.gl();
    EnsureTargets(k.width, k.height);
    const int w = k.width, h = k.height;
    const Eigen::Isometry3d X_C_W = X_W_camera.inverse();
    const Mat4f clip = ClipFromCamera(k, config.near_m, config.far_m);
    for (auto& [key, m] : meshes) m.used = false;

    gl.glViewport(0, 0, w, h);
    gl.glEnable(GL_DEPTH_TEST);
    gl.glDepthFunc(GL_LESS);
    gl.glDepthMask(GL_TRUE);
    const float one = 1.0f, zero4[4] = {0, 0, 0, 0};
    const float bg[4] = {static_cast<float>(config.background_rgb[0]),
                         static_cast<float>(config.background_rgb[1]),
                         static_cast<float>(config.background_rgb[2]), 1.0f};
    // Solids: the meshes (or the copy of the same pass of an earlier frame:
    // the same pixels, bit for bit), then the tubes.
    gl.glBindFramebuffer(GL_FRAMEBUFFER, fbo_scene);
    const bool reuse = config.reuse_unchanged_meshes && !scene.meshes.empty();
    const bool repeat = reuse && MeshPassRepeats(scene, X_C_W, k);
    if (repeat) {
      CopyTargets(fbo_meshes, fbo_scene);
      for (const MeshInstance& inst : scene.meshes)
        if (auto it = meshes.find(inst.mesh.get()); it != meshes.end()) it->second.used = true;
    } else {
      gl.glClearBufferfv(GL_COLOR, 0, bg);
      gl.glClearBufferfv(GL_COLOR, 1, zero4);
      gl.glClearBufferfv(GL_COLOR, 2, zero4);
      gl.glClearBufferfv(GL_DEPTH, 0, &one);
      mesh_pass_valid = false;
      DrawSolids(scene, X_C_W, clip, k, /*meshes=*/true, /*tubes=*/false);
      if (reuse) {
        CopyTargets(fbo_scene, fbo_meshes);
        mesh_pass.meshes = scene.meshes;
        mesh_pass.X_C_W = X_C_W.matrix();
        mesh_pass.k = k;
        mesh_pass_valid = true;
      }
    }
    DrawSolids(scene, X_C_W, clip, k, /*meshes=*/false, /*tubes=*/true);
    // Liquid front surface (nearest sphere per pixel).
    gl.glBindFramebuffer(GL_FRAMEBUFFER, fbo_liquid);
    gl.glClearBufferfv(GL_COLOR, 0, zero4);
    gl.glClearBufferfv(GL_DEPTH, 0, &one);
    Box box;
    const double r_liquid = DrawLiquid(scene, k, X_C_W, clip, box);
    gl.glDisable(GL_DEPTH_TEST);
    gl.glBindVertexArray(vao_empty);
    // Screen-space smoothing: horizontal then vertical bilateral pass.
    GLuint liquid_z = tex_liquid_z;
    const double smooth_m = config.liquid_smoothing_scale * r_liquid / config.liquid_radius_scale;
    const bool liquid_seen = r_liquid > 0.0 && box.x1 >= 0;
    // The full-screen passes only touch the liquid's box (plus the filter reach).
    const int m = config.liquid_smoothing_max_px + 2;
    const int x0 = std::clamp(box.x0 - m, 0, w), y0 = std::clamp(box.y0 - m, 0, h);
    const int x1 = std::clamp(box.x1 + m + 1, 0, w), y1 = std::clamp(box.y1 + m + 1, 0, h);
    if (liquid_seen && smooth_m > 0.0 && config.liquid_smoothing_max_px > 0) {
      for (GLuint fbo : fbo_smooth) {  // cleared whole: pass 2 reads beyond the box
        gl.glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        gl.glClearBufferfv(GL_COLOR, 0, zero4);
      }
      gl.glEnable(GL_SCISSOR_TEST);
      gl.glScissor(x0, y0, x1 - x0, y1 - y0);
      gl.glUseProgram(prog_smooth);
      const int dirs[2][2] = {{1, 0}, {0, 1}};
      for (int pass = 0; pass < 2; ++pass) {
        gl.glBindFramebuffer(GL_FRAMEBUFFER, fbo_smooth[pass]);
        BindTex(0, liquid_z, prog_smooth, "u_z");
        SetIvec2(prog_smooth, "u_dir", dirs[pass][0], dirs[pass][1]);
        SetIvec2(prog_smooth, "u_size", w, h);
        gl.glUniform1f(U(prog_smooth, "u_radius_px_m"), static_cast<float>(smooth_m * k.fx));
        gl.glUniform1i(U(prog_smooth, "u_max_px"), config.liquid_smoothing_max_px);
        gl.glUniform1f(U(prog_smooth, "u_sigma_z"), static_cast<float>(2.0 * r_liquid));
        gl.glDrawArrays(GL_TRIANGLES, 0, 3);
        liquid_z = tex_smooth[pass];
      }
    }
    // Composite: the liquid surface over the solids, by the depth test.
    if (liquid_seen) {
      gl.glEnable(GL_SCISSOR_TEST);
      gl.glScissor(x0, y0, x1 - x0, y1 - y0);
      gl.glBindFramebuffer(GL_FRAMEBUFFER, fbo_scene);
      gl.glEnable(GL_DEPTH_TEST);
      gl.glUseProgram(prog_composite);
      BindTex(0, liquid_z, prog_composite, "u_liquid_z");
      SetIvec2(prog_composite, "u_size", w, h);
      gl.glUniform4f(U(prog_composite, "u_k"), static_cast<float>(k.fx), static_cast<float>(k.fy),
                     static_cast<float>(k.cx), static_cast<float>(k.cy));
      const double n = config.near_m, f = config.far_m;
      gl.glUniform2f(U(prog_composite, "u_depth_ab"), static_cast<float>((f + n) / (f - n)),
                     static_cast<float>(-2.0 * f * n / (f - n)));
      Rgb(gl, U(prog_composite, "u_liquid_rgb"), config.liquid_rgb);
      gl.glUniform4f(U(prog_composite, "u_liquid_mat"), 0.25f, 0.75f,
                     static_cast<float>(config.liquid_specular),
                     static_cast<float>(config.liquid_shininess));
      gl.glUniform1f(U(prog_composite, "u_normal_dz"),
                     static_cast<float>(std::max(4.0 * r_liquid, 1e-4)));
      SetLight(prog_composite);
      gl.glDrawArrays(GL_TRIANGLES, 0, 3);
      gl.glDisable(GL_DEPTH_TEST);
    }
    gl.glDisable(GL_SCISSOR_TEST);

    // Read back; rows come out top first because of the projection.
    out.width = w;
    out.height = h;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    out.rgb.resize(3 * n);
    out.depth_m.resize(n);
    gl.glBindFramebuffer(GL_FRAMEBUFFER, fbo_scene);
    gl.glPixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.glReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, out.rgb.data());
    gl.glReadBuffer(GL_COLOR_ATTACHMENT1);
    gl.glReadPixels(0, 0, w, h, GL_RED, GL_FLOAT, out.depth_m.data());
    if (request.labels) {
      out.labels.resize(n);
      gl.glReadBuffer(GL_COLOR_ATTACHMENT2);
      gl.glReadPixels(0, 0, w, h, GL_RED, GL_UNSIGNED_BYTE, out.labels.data());
    } else {
      out.labels.clear();
    }
    gl.glBindFramebuffer(GL_FRAMEBUFFER, 0);
    ctx.Check("drawing the frame");
    // Meshes not in this scene leave the cache.
    for (auto it = meshes.begin(); it != meshes.end();) {
      if (!it->second.used) {
        ReleaseMesh(it->second);
        it = meshes.erase(it);
      } else {
        ++it;
      }
    }
    detail::ApplySensorNoise(config.sensor, scene.noise_stream, out);
  }

  void SetIvec2(GLuint prog, const char* name, int a, int b) {
    ctx.gl().glUniform2i(U(prog, name), a, b);
  }
};

Renderer::Renderer(const RenderConfig& config) {
  if (std::string err = ValidateConfig(config); !err.empty())
    throw std::invalid_argument("RenderConfig: " + err);
  impl_ = std::make_unique<Impl>(config);
}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

RenderOutput Renderer::Render(const RenderScene& scene, const CameraIntrinsics& intrinsics,
                              const Eigen::Isometry3d& X_W_camera, const RenderRequest& request) {
  RenderOutput out;
  impl_->Render(scene, intrinsics, X_W_camera, request, out);
  return out;
}

void Renderer::RenderInto(const RenderScene& scene, const CameraIntrinsics& intrinsics,
                          const Eigen::Isometry3d& X_W_camera, const RenderRequest& request,
                          RenderOutput& out) {
  impl_->Render(scene, intrinsics, X_W_camera, request, out);
}

const RenderConfig& Renderer::config() const { return impl_->config; }

std::string Renderer::gl_renderer() const {
  impl_->ctx.MakeCurrent();
  const GLubyte* s = impl_->ctx.gl().glGetString(GL_RENDERER);
  return s ? reinterpret_cast<const char*>(s) : "";
}

}  // namespace ctcr::engine::render
