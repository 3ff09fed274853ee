#pragma once
// Renderer settings: colours, liquid surface, ring widths, sensor effects.
// Loaded from YAML through the project config layer (tools/config/config.h);
// this header needs no library. Colours are display (sRGB) values in 0..1.

#include <array>
#include <cstdint>
#include <string>

namespace ctcr::engine::render {

/// Sensor effects of the kind RGB-D cameras show; all off by default.
struct SensorNoiseConfig {
  bool enabled = false;
  std::int64_t seed = 1;              ///< with RenderScene::noise_stream
  double rgb_sigma = 0.0;             ///< Gaussian RGB noise, in 0..255 units
  double depth_sigma_at_1m_m = 0.0;   ///< depth noise sigma = this * z^2 (stereo model), m at 1 m
  double hole_fraction = 0.0;         ///< random invalid depth pixels, fraction
  double edge_hole_jump_mm = 0.0;     ///< invalidate depth next to jumps above this (0 = off), mm
  double min_range_mm = 0.0;          ///< depth closer than this is invalid (0 = off), mm
  double max_range_mm = 0.0;          ///< depth farther than this is invalid (0 = off), mm

  template <class A>
  void Serialize(A& a) {
    a("enabled", enabled, "Apply the sensor effects below");
    a("seed", seed, 0, 9.0e15, "Seed of the noise generator (frames add RenderScene::noise_stream)");
    a("rgb_sigma", rgb_sigma, 0.0, 100.0, "Gaussian RGB noise sigma in 0..255 units");
    a("depth_sigma_at_1m_m", depth_sigma_at_1m_m, 0.0, 0.1,
      "Depth noise sigma at 1 m (m); scales with z^2 like a stereo sensor");
    a("hole_fraction", hole_fraction, 0.0, 1.0, "Fraction of depth pixels randomly invalid");
    a("edge_hole_jump_mm", edge_hole_jump_mm, 0.0, 1000.0,
      "Invalidate depth on both sides of depth jumps larger than this (mm, 0 = off)");
    a("min_range_mm", min_range_mm, 0.0, 10000.0, "Minimum valid range (mm, 0 = off)");
    a("max_range_mm", max_range_mm, 0.0, 100000.0, "Maximum valid range (mm, 0 = off)");
  }
};

struct RenderConfig {
  double near_m = 0.005;  ///< clip plane, m
  double far_m = 5.0;     ///< clip plane, m
  std::array<double, 3> background_rgb = {0.10, 0.10, 0.12};
  std::array<double, 3> phantom_rgb = {0.92, 0.90, 0.84};  ///< white, bone-like
  std::array<double, 3> liquid_rgb = {0.50, 0.02, 0.03};   ///< blood red
  double liquid_specular = 0.6;
  double liquid_shininess = 80.0;
  /// Impostor sphere radius / particle radius: > 1 closes the gaps between
  /// neighbouring particles so the liquid reads as one surface.
  double liquid_radius_scale = 1.6;
  /// Screen-space smoothing of the liquid depth (bilateral), radius as a
  /// multiple of the particle radius; 0 = off.
  double liquid_smoothing_scale = 2.0;
  int liquid_smoothing_max_px = 6;  ///< cap of the smoothing half-width, px
  /// Skip the liquid particles that nearer ones hide at every pixel they could
  /// reach (most of a pool: the liquid is opaque). The frame is bit-identical
  /// either way; false draws every particle (the reference, and slower).
  bool liquid_cull_hidden = true;
  std::array<double, 3> tube_rgb = {0.62, 0.63, 0.66};  ///< metallic grey
  double tube_specular = 0.9;
  double tube_shininess = 60.0;
  int tube_sides = 24;  ///< facets around a tube (shading is smooth)
  /// Skip the back faces of closed, consistently oriented meshes (the
  /// phantoms) when the eye is outside them: they cannot show, and a software
  /// rasteriser pays for every triangle. false draws them (the reference).
  bool cull_closed_back_faces = true;
  /// Reuse the meshes' pass of the previous frame when the meshes, their
  /// poses and materials and the camera are all the same (a fixed camera on a
  /// static phantom): a copy of the same pixels. false draws them every frame.
  bool reuse_unchanged_meshes = true;
  std::array<double, 3> green_rgb = {0.10, 0.75, 0.20};
  std::array<double, 3> yellow_rgb = {0.95, 0.85, 0.10};
  double green_ring_offset_mm = 0.0;  ///< tip -> start of the green ring, mm of arc
  double green_ring_width_mm = 2.0;   ///< mm of arc
  double ring_gap_mm = 0.0;           ///< green end -> yellow start, mm of arc
  double yellow_ring_width_mm = 3.0;  ///< mm of arc
  /// Key light direction in the camera frame (towards the light; normalised).
  std::array<double, 3> light_dir_camera = {-0.3, -0.6, -0.75};
  SensorNoiseConfig sensor;

  template <class A>
  void Serialize(A& a) {
    a("near_m", near_m, 1e-4, 1.0, "Near clip plane (m)");
    a("far_m", far_m, 0.01, 1000.0, "Far clip plane (m)");
    a("background_rgb", background_rgb, 0.0, 1.0, "Background colour");
    a("phantom_rgb", phantom_rgb, 0.0, 1.0, "Phantom colour (white, bone-like)");
    a("liquid_rgb", liquid_rgb, 0.0, 1.0, "Liquid colour (blood red)");
    a("liquid_specular", liquid_specular, 0.0, 4.0, "Liquid highlight weight");
    a("liquid_shininess", liquid_shininess, 1.0, 1000.0, "Liquid Blinn-Phong exponent");
    a("liquid_radius_scale", liquid_radius_scale, 0.5, 5.0,
      "Drawn sphere radius / particle radius (>1 closes gaps between particles)");
    a("liquid_smoothing_scale", liquid_smoothing_scale, 0.0, 20.0,
      "Screen-space liquid depth smoothing radius / particle radius (0 = off)");
    a("liquid_smoothing_max_px", liquid_smoothing_max_px, 0, 32,
      "Largest smoothing half-width (px)");
    a("liquid_cull_hidden", liquid_cull_hidden,
      "Skip liquid particles hidden by nearer ones (same frame, faster; false draws all)");
    a("tube_rgb", tube_rgb, 0.0, 1.0, "Tube colour (metallic)");
    a("tube_specular", tube_specular, 0.0, 4.0, "Tube highlight weight");
    a("tube_shininess", tube_shininess, 1.0, 1000.0, "Tube Blinn-Phong exponent");
    a("tube_sides", tube_sides, 6, 128, "Facets around the tube");
    a("cull_closed_back_faces", cull_closed_back_faces,
      "Skip back faces of closed meshes seen from outside (same frame, faster; false draws all)");
    a("reuse_unchanged_meshes", reuse_unchanged_meshes,
      "Reuse the last frame's mesh pass when meshes, poses and camera repeat (same frame, faster)");
    a("green_rgb", green_rgb, 0.0, 1.0, "Green (distal) marker colour");
    a("yellow_rgb", yellow_rgb, 0.0, 1.0, "Yellow (proximal) marker colour");
    a("green_ring_offset_mm", green_ring_offset_mm, 0.0, 100.0,
      "Arc length from the tip to the green ring (mm)");
    a("green_ring_width_mm", green_ring_width_mm, 0.0, 100.0, "Green ring width (mm)");
    a("ring_gap_mm", ring_gap_mm, 0.0, 100.0, "Gap between green and yellow rings (mm)");
    a("yellow_ring_width_mm", yellow_ring_width_mm, 0.0, 100.0, "Yellow ring width (mm)");
    a("light_dir_camera", light_dir_camera, -1.0, 1.0,
      "Direction towards the key light in the camera frame (x right, y down, z forward)");
    a("sensor", sensor, "Sensor effects (off by default)");
  }
  std::string Check() const {
    if (!(far_m > near_m)) return "far_m must be larger than near_m";
    const auto& l = light_dir_camera;
    if (l[0] * l[0] + l[1] * l[1] + l[2] * l[2] < 1e-12) return "light_dir_camera must not be zero";
    return "";
  }
};

}  // namespace ctcr::engine::render
