#pragma once
// Plain data the renderer draws and returns. Independent of the world's,
// robot's and fluid's own types: the world copies what it wants drawn into a
// RenderScene. Frames: W is the world (z up, gravity -z); the camera frame C
// follows OpenCV (z forward along the optical axis, x right, y down in the
// image). No OpenGL / OSMesa type appears here.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ctcr::engine::render {

/// Pinhole intrinsics in pixels. Pixel (u, v) = (0, 0) is the centre of the
/// top-left pixel (OpenCV): u = fx x/z + cx, v = fy y/z + cy.
struct CameraIntrinsics {
  int width = 540;    ///< px
  int height = 540;   ///< px
  double fx = 500.0;  ///< px
  double fy = 500.0;  ///< px
  double cx = 269.5;  ///< px
  double cy = 269.5;  ///< px
};

/// Ground-truth pixel classes. The numeric values are part of the dataset
/// format (labels/*.png and manifest.json "labels").
enum class Label : std::uint8_t {
  kBackground = 0,
  kPhantom = 1,
  kLiquid = 2,
  kTube = 3,
  kGreenMarker = 4,
  kYellowMarker = 5,
};
inline constexpr int kLabelCount = 6;
/// "background", "phantom", "liquid", "tube", "green_marker", "yellow_marker".
const char* LabelName(Label label);

/// Blinn-Phong surface; colours are display (sRGB) values in 0..1.
struct Material {
  std::array<float, 3> rgb = {0.8f, 0.8f, 0.8f};
  float ambient = 0.25f;     ///< fraction of rgb lit by the ambient term
  float diffuse = 0.75f;     ///< Lambert weight
  float specular = 0.1f;     ///< weight of the white highlight
  float shininess = 16.0f;   ///< Blinn-Phong exponent
};

/// Triangle mesh in its own frame M (m). Give it to the renderer through a
/// shared_ptr and never change it afterwards: the renderer keeps a GPU copy
/// keyed on the pointer. Without normals (normals_M empty) faces are drawn
/// flat; with one normal per vertex they are smoothly shaded.
struct TriMesh {
  std::vector<Eigen::Vector3f> vertices_M;       ///< m
  std::vector<Eigen::Vector3f> normals_M;        ///< unit, optional
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

/// One mesh placed in the world. `material` empty: the renderer's configured
/// colour for `label` is used (phantom_rgb for kPhantom).
struct MeshInstance {
  std::shared_ptr<const TriMesh> mesh;
  Eigen::Isometry3d X_W_mesh = Eigen::Isometry3d::Identity();
  Label label = Label::kPhantom;
  bool use_material = false;
  Material material;
};

/// Liquid as particles; drawn as one continuous opaque surface.
struct LiquidParticles {
  std::vector<Eigen::Vector3f> p_W;  ///< particle centres, m
  float radius_m = 0.25e-3f;         ///< particle radius, m
};

/// A tube body along its backbone, ordered from the base to the distal tip
/// (the last point). Segment i joins points i and i+1 and has radius_m[i]
/// (the outer radius of the outermost tube present there). The green and
/// yellow rings are painted by arc length from the tip (RenderConfig).
struct TubeBody {
  std::vector<Eigen::Vector3d> p_W_backbone;  ///< m, base -> tip
  std::vector<double> radius_m;               ///< m, one per segment
  bool draw_markers = true;                   ///< paint the two tip rings
};

/// What one frame shows.
struct RenderScene {
  std::vector<MeshInstance> meshes;
  std::vector<LiquidParticles> liquids;
  std::vector<TubeBody> tubes;
  /// Sensor noise draws from (RenderConfig::sensor.seed, noise_stream): give
  /// the frame number so successive frames get fresh noise while the same
  /// scene and stream always render bit-identically.
  std::uint64_t noise_stream = 0;
};

/// What to compute. Labels cost one more readback and can be skipped.
struct RenderRequest {
  bool labels = true;
};

/// One frame, row-major from the top-left pixel.
struct RenderOutput {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;   ///< RGB8, 3 bytes per pixel
  std::vector<float> depth_m;      ///< z along the optical axis, m; 0 = invalid/background
  std::vector<std::uint8_t> labels;  ///< Label values; empty when not requested
};

}  // namespace ctcr::engine::render
