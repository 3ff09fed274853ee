#pragma once
// Private to the renderer: drops the liquid particles that cannot show.
//
// The liquid is opaque and every particle is drawn as an exact sphere, so a
// pixel shows the nearest sphere there. Most particles of a pool are covered
// by nearer ones at every pixel they touch; drawing them costs a software
// rasteriser most of a frame and changes nothing. This casts the impostor
// shader's pixel rays on the CPU, in double precision, with margins that
// cover the shader's float rounding and the depth buffer's resolution.
// Spheres go front to back by centre depth; each is tested against zhi, per
// pixel the smallest upper bound of the depth of the spheres kept so far that
// certainly cover that pixel. A sphere is dropped when zhi is below a lower
// bound of its own depth at every pixel its sprite might reach; otherwise it
// is kept and lowers zhi where it certainly covers. A dropped sphere thus
// loses the depth test at every pixel it could reach to a kept sphere that is
// nearer by more than the depth buffer resolves: the liquid's depth image,
// hence the frame, is bit-identical to drawing every particle.

#include "engine/render/render_types.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace ctcr::engine::render::detail {

/// One set of particles drawn as spheres of radius radius_m (m).
struct LiquidCullInput {
  const std::vector<Eigen::Vector3f>* p_W = nullptr;
  double radius_m = 0.0;
};

/// The view the impostor pass draws with.
struct LiquidCullView {
  CameraIntrinsics k;
  Eigen::Isometry3d X_C_W = Eigen::Isometry3d::Identity();
  double near_m = 0.0;  ///< clip planes of the projection, m
  double far_m = 0.0;
  double max_point_size_px = 1.0;  ///< the driver's largest point sprite
};

/// Reused buffers (no per-frame allocation once warm).
class LiquidCuller {
 public:
  /// kept[s] receives the particles of sets[s] that may show, in their input
  /// order (the draw order, hence ties, stay as they were).
  /// @throws std::invalid_argument if a position is not finite.
  void Cull(const std::vector<LiquidCullInput>& sets, const LiquidCullView& view,
            std::vector<std::vector<Eigen::Vector3f>>& kept);

 private:
  struct Sphere {
    Eigen::Vector3d c;  ///< centre in the camera frame C, m
    double r = 0.0;     ///< m
    double u = 0.0, v = 0.0;  ///< projected centre, px
    double ext = 0.0;         ///< half-size of the shader's point sprite, px
    int set = 0;
    std::int32_t index = 0;
    bool drawn = false;     ///< the vertex shader may emit it
    bool uncertain = false;  ///< at the shader's near-skip threshold: kept as it is
    bool occluder = false;  ///< its sprite certainly reaches the pixels it covers
  };
  std::vector<Sphere> spheres_;
  std::vector<std::int32_t> order_;  ///< front to back
  std::vector<std::int32_t> bin_start_;
  std::vector<std::uint8_t> keep_;
  std::vector<float> zhi_;  ///< per pixel, m; +inf where no sphere certainly covers
  std::vector<double> ray_x_, ray_y_;  ///< (u - cx) / fx per column, (v - cy) / fy per row
};

}  // namespace ctcr::engine::render::detail
