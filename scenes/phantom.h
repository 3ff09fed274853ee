#pragma once
// The phantoms: a solid cube minus cavity primitives cut into its top face.
//
// Phantom frame P: origin at the centre of the cube's top face, +z up (out of
// the top face); the cube occupies x, y in [-a/2, a/2] and z in [-a, 0]
// (a = cube size, 30 mm for every phantom of the paper). The one geometric
// description gives the signed distance (fluid boundary, depth of contact),
// the triangle mesh (FCL, Bullet, renderer, OBJ) and the cavity volume (fill).

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

#include "scenes/triangle_mesh.h"

namespace ctcr::scenes {

/// One primitive removed from the cube. Keys speak mm / degrees; the Phantom
/// converts them to metres / radians once.
///  - sphere:      center_mm, radius_mm (a hemisphere when centred on the top face)
///  - capsule:     a_mm, b_mm (segment end points), radius_mm
///  - rounded_box: center_mm, half_extents_mm (outer, rounding included),
///                 rounding_mm, yaw_deg (about +z)
struct CavitySpec {
  std::string shape = "sphere";
  std::array<double, 3> center_mm{0.0, 0.0, 0.0};
  double radius_mm = 5.0;
  std::array<double, 3> a_mm{0.0, 0.0, 0.0};
  std::array<double, 3> b_mm{0.0, 0.0, 0.0};
  std::array<double, 3> half_extents_mm{5.0, 5.0, 1.0};
  double rounding_mm = 1.0;
  double yaw_deg = 0.0;

  template <class A>
  void Serialize(A& a) {
    a.Choice("shape", shape, {"sphere", "capsule", "rounded_box"}, "Cavity primitive");
    a("center_mm", center_mm, -50.0, 50.0, "Centre in frame P (sphere, rounded_box), mm");
    a("radius_mm", radius_mm, 0.1, 50.0, "Radius (sphere, capsule), mm");
    a("a_mm", a_mm, -50.0, 50.0, "First segment end (capsule), mm");
    a("b_mm", b_mm, -50.0, 50.0, "Second segment end (capsule), mm");
    a("half_extents_mm", half_extents_mm, 0.1, 50.0,
      "Outer half extents, rounding included (rounded_box), mm");
    a("rounding_mm", rounding_mm, 0.0, 50.0, "Edge rounding radius (rounded_box), mm");
    a("yaw_deg", yaw_deg, -360.0, 360.0, "Rotation about +z (rounded_box), deg");
  }
  std::string Check() const;
};

struct PhantomSpec {
  double cube_size_mm = 30.0;
  double min_wall_mm = 1.0;  ///< cavities must keep this much material to the sides and bottom
  std::vector<CavitySpec> cavities;

  template <class A>
  void Serialize(A& a) {
    a("cube_size_mm", cube_size_mm, 5.0, 200.0, "Edge length of the phantom cube, mm");
    a("min_wall_mm", min_wall_mm, 0.0, 20.0,
      "Least material a cavity must leave to the cube's sides and bottom, mm");
    a("cavities", cavities, "Primitives cut from the cube (union)");
  }
  /// Also checks that no cavity breaks through the sides or the bottom.
  std::string Check() const;
};

/// Axis-aligned box, m.
struct Aabb {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
};

class Phantom {
 public:
  /// @throws std::invalid_argument if spec.Check() fails.
  explicit Phantom(const PhantomSpec& spec);

  /// Signed distance to the phantom surface, m: negative inside the solid
  /// material, positive in air (and in the cavities). Exact for each primitive;
  /// the cube-minus-union combination (max / min) is exact away from the rims
  /// and a lower bound on |d| near them, with an exact sign everywhere.
  double SignedDistance(const Eigen::Vector3d& p_P) const;
  /// Unit outward gradient of SignedDistance (points from solid into air).
  Eigen::Vector3d Gradient(const Eigen::Vector3d& p_P) const;
  /// Signed distance to the cavity union alone, m (negative inside a cavity).
  double CavityDistance(const Eigen::Vector3d& p_P) const;
  /// True in a cavity below the top face, i.e. where liquid can rest.
  bool InCavity(const Eigen::Vector3d& p_P) const;

  /// The cube, m, frame P.
  Aabb BodyAabb() const;
  /// Bounding box of the cavities clipped to the cube, m, frame P.
  Aabb CavityAabb() const;
  double cube_size_m() const { return size_m_; }

  /// Watertight surface of the solid with outward normals, from the SDF by
  /// marching tetrahedra on a grid of `cell_m`, vertices projected onto the
  /// zero level set. @throws std::invalid_argument if cell_m is not in
  /// [cube/2000, cube/4].
  TriangleMesh Mesh(double cell_m) const;

  const PhantomSpec& spec() const { return spec_; }

 private:
  struct Primitive {
    enum class Shape { kSphere, kCapsule, kRoundedBox } shape = Shape::kSphere;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();  // m: centre (sphere, box)
    Eigen::Vector3d a = Eigen::Vector3d::Zero();  // m: capsule ends
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    Eigen::Vector3d core = Eigen::Vector3d::Zero();  // m: box half extents minus rounding
    double r = 0.0;                                   // m: radius / rounding
    double cos_yaw = 1.0, sin_yaw = 0.0;
    double Distance(const Eigen::Vector3d& p) const;
  };
  PhantomSpec spec_;
  double size_m_ = 0.03;
  std::vector<Primitive> prims_;
};

}  // namespace ctcr::scenes
