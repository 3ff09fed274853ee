#pragma once
// Private to the renderer: GLSL 3.30 core sources. Every pass works in the
// OpenCV camera frame C (x right, y down, z forward); the projection maps
// image row v to window row v, so glReadPixels returns rows top first.

namespace ctcr::engine::render::detail {

/// Shared Blinn-Phong: key light u_light plus a weak fill light at the camera.
#define CTCR_GLSL_SHADE                                                                  \
  "uniform vec3 u_light;\n"                                                              \
  "vec3 Shade(vec3 n, vec3 V, vec3 base, vec4 m) {\n"                                    \
  "  float d = max(dot(n, u_light), 0.0);\n"                                             \
  "  float fill = max(dot(n, V), 0.0);\n"                                                \
  "  vec3 H = normalize(u_light + V);\n"                                                 \
  "  float s = d > 0.0 ? pow(max(dot(n, H), 0.0), m.w) : 0.0;\n"                         \
  "  float sf = pow(fill, m.w);\n"                                                       \
  "  vec3 c = base * (m.x + m.y * (0.8 * d + 0.35 * fill)) + vec3(m.z * (s + 0.25 * sf));\n" \
  "  return clamp(c, 0.0, 1.0);\n"                                                       \
  "}\n"

inline constexpr const char* kSurfaceVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in float a_s;
uniform mat4 u_cam_from_model;
uniform mat4 u_clip_from_cam;
out vec3 v_p;
out vec3 v_n;
out float v_s;
void main() {
  vec4 p = u_cam_from_model * vec4(a_pos, 1.0);
  v_p = p.xyz;
  v_n = mat3(u_cam_from_model) * a_normal;
  v_s = a_s;
  gl_Position = u_clip_from_cam * p;
}
)";

inline constexpr const char* kSurfaceFs = "#version 330 core\n" CTCR_GLSL_SHADE R"(
in vec3 v_p;
in vec3 v_n;
in float v_s;
uniform vec3 u_rgb;
uniform vec4 u_mat;      // ambient, diffuse, specular, shininess
uniform int u_label;
uniform int u_rings;     // 1: paint the markers by arc length from the tip
uniform vec4 u_ring_s;   // green [x, y], yellow [z, w], m of arc from the tip
uniform vec3 u_green;
uniform vec3 u_yellow;
uniform vec4 u_paint;    // marker paint material
layout(location = 0) out vec4 o_rgb;
layout(location = 1) out float o_z;
layout(location = 2) out float o_label;  // label / 255 in an R8 target
void main() {
  vec3 V = normalize(-v_p);
  vec3 n = v_n;
  if (dot(n, n) < 0.25) n = cross(dFdx(v_p), dFdy(v_p));  // no normals given: flat faces
  n = dot(n, n) > 0.0 ? normalize(n) : V;
  if (dot(n, V) < 0.0) n = -n;  // two-sided
  vec3 base = u_rgb;
  vec4 m = u_mat;
  int label = u_label;
  if (u_rings != 0) {
    if (v_s >= u_ring_s.x && v_s <= u_ring_s.y) { base = u_green; m = u_paint; label = 4; }
    else if (v_s >= u_ring_s.z && v_s <= u_ring_s.w) { base = u_yellow; m = u_paint; label = 5; }
  }
  o_rgb = vec4(Shade(n, V, base, m), 1.0);
  o_z = v_p.z;
  o_label = float(label) / 255.0;
}
)";

// Liquid spheres as point sprites: one vertex per particle (cheap set-up on
// a software rasteriser); the sprite covers the sphere's projection and the
// fragment shader casts the pixel's ray against the exact sphere.
inline constexpr const char* kImpostorVs = R"(#version 330 core
layout(location = 1) in vec3 a_center_W;
uniform mat4 u_cam_from_world;
uniform mat4 u_clip_from_cam;
uniform float u_radius;
uniform vec2 u_f;  // fx, fy (px)
flat out vec3 v_c;
void main() {
  vec3 c = (u_cam_from_world * vec4(a_center_W, 1.0)).xyz;
  v_c = c;
  if (c.z <= u_radius) {  // reaches behind the near region: not drawn
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    gl_PointSize = 1.0;
    return;
  }
  gl_Position = u_clip_from_cam * vec4(c, 1.0);
  // Half-extent of the silhouette in px, bounded generously: f r / (z - r)
  // plus the off-axis stretch |xy| r / z^2 terms.
  float zr = c.z - u_radius;
  float ext = max(u_f.x, u_f.y) * u_radius * (1.0 + length(c.xy) / zr) / zr;
  gl_PointSize = 2.0 * ext + 2.0;
}
)";

inline constexpr const char* kImpostorFs = R"(#version 330 core
flat in vec3 v_c;
uniform float u_radius;
uniform vec4 u_k;         // fx, fy, cx, cy
uniform vec2 u_depth_ab;  // window depth = 0.5 (A + B / z) + 0.5
layout(location = 0) out float o_z;
void main() {
  vec2 px = gl_FragCoord.xy - 0.5;
  vec3 v = normalize(vec3((px.x - u_k.z) / u_k.x, (px.y - u_k.w) / u_k.y, 1.0));
  float b = dot(v, v_c);
  vec3 h = v_c - b * v;  // closest approach of the ray to the centre
  float disc = u_radius * u_radius - dot(h, h);
  if (disc < 0.0) discard;
  float z = (b - sqrt(disc)) * v.z;
  if (z <= 0.0) discard;
  o_z = z;
  gl_FragDepth = 0.5 * (u_depth_ab.x + u_depth_ab.y / z) + 0.5;
}
)";

inline constexpr const char* kFullscreenVs = R"(#version 330 core
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}
)";

// Separable bilateral filter of the liquid depth (screen-space smoothing).
inline constexpr const char* kSmoothFs = R"(#version 330 core
uniform sampler2D u_z;
uniform ivec2 u_dir;
uniform ivec2 u_size;
uniform float u_radius_px_m;  // filter half-width in px times z (m)
uniform int u_max_px;
uniform float u_sigma_z;      // m
layout(location = 0) out float o_z;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  float z0 = texelFetch(u_z, p, 0).r;
  if (z0 <= 0.0) { o_z = 0.0; return; }
  float rad = min(float(u_max_px), u_radius_px_m / z0);
  int n = int(rad + 0.5);
  if (n < 1) { o_z = z0; return; }
  float inv2s2 = 2.0 / (rad * rad);  // sigma = rad / 2
  float wsum = 0.0;
  float zsum = 0.0;
  for (int i = -n; i <= n; ++i) {
    ivec2 q = clamp(p + i * u_dir, ivec2(0), u_size - 1);
    float z = texelFetch(u_z, q, 0).r;
    if (z <= 0.0) continue;
    float dz = (z - z0) / u_sigma_z;
    float w = exp(-float(i * i) * inv2s2 - dz * dz);
    wsum += w;
    zsum += w * z;
  }
  o_z = zsum / wsum;
}
)";

// Liquid surface drawn over the solids' targets: where the (smoothed) liquid
// depth is nearer than the solids' depth buffer, it takes colour, z and label.
inline constexpr const char* kCompositeFs = "#version 330 core\n" CTCR_GLSL_SHADE R"(
uniform sampler2D u_liquid_z;
uniform vec2 u_depth_ab;   // window depth = 0.5 (A + B / z) + 0.5
uniform ivec2 u_size;
uniform vec4 u_k;          // fx, fy, cx, cy
uniform vec3 u_liquid_rgb;
uniform vec4 u_liquid_mat;
uniform float u_normal_dz; // neighbours farther than this in z are another surface, m
layout(location = 0) out vec4 o_rgb;
layout(location = 1) out float o_z;
layout(location = 2) out float o_label;  // label / 255 in an R8 target
vec3 Unproject(ivec2 q, float z) {
  return vec3((float(q.x) - u_k.z) / u_k.x * z, (float(q.y) - u_k.w) / u_k.y * z, z);
}
float Lz(ivec2 q) {
  if (q.x < 0 || q.y < 0 || q.x >= u_size.x || q.y >= u_size.y) return 0.0;
  return texelFetch(u_liquid_z, q, 0).r;
}
// Tangent along one image axis from the neighbour with the smaller jump.
vec3 Tangent(ivec2 p, vec3 c, float z, ivec2 d) {
  float za = Lz(p + d);
  float zb = Lz(p - d);
  bool va = za > 0.0 && abs(za - z) < u_normal_dz;
  bool vb = zb > 0.0 && abs(zb - z) < u_normal_dz;
  if (va && (!vb || abs(za - z) <= abs(zb - z))) return Unproject(p + d, za) - c;
  if (vb) return c - Unproject(p - d, zb);
  return Unproject(p + d, z) - c;
}
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  float zl = texelFetch(u_liquid_z, p, 0).r;
  if (zl <= 0.0) discard;
  gl_FragDepth = 0.5 * (u_depth_ab.x + u_depth_ab.y / zl) + 0.5;
  vec3 c = Unproject(p, zl);
  vec3 n = cross(Tangent(p, c, zl, ivec2(1, 0)), Tangent(p, c, zl, ivec2(0, 1)));
  vec3 V = normalize(-c);
  n = dot(n, n) > 0.0 ? normalize(n) : V;
  if (dot(n, V) < 0.0) n = -n;
  o_rgb = vec4(Shade(n, V, u_liquid_rgb, u_liquid_mat), 1.0);
  o_z = zl;
  o_label = 2.0 / 255.0;
}
)";

}  // namespace ctcr::engine::render::detail
