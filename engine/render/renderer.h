#pragma once
// Headless OpenGL renderer (OSMesa, core profile 3.3): RGB, metric depth and
// ground-truth labels of a RenderScene seen by a pinhole camera. One Renderer
// owns one GL context; use it from one thread at a time (it makes its
// context current on every Render call).

#include "engine/render/render_config.h"
#include "engine/render/render_types.h"

#include <memory>
#include <string>

namespace ctcr::engine::render {

class Renderer {
 public:
  /// @throws std::invalid_argument on a bad config (names the key).
  /// @throws std::runtime_error if OSMesa cannot create a 3.3 core context.
  explicit Renderer(const RenderConfig& config = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  /// Draws one frame. Deterministic: the same inputs give bit-identical
  /// outputs. Depth is z along the optical axis in metres (0 = nothing).
  /// @throws std::invalid_argument on bad intrinsics (non-positive sizes or
  ///   focal lengths) or scene data (radius count, non-finite values).
  /// @throws std::runtime_error if the GL driver cannot allocate or draw the
  ///   frame (e.g. a size beyond the driver's limit), never a black image.
  RenderOutput Render(const RenderScene& scene, const CameraIntrinsics& intrinsics,
                      const Eigen::Isometry3d& X_W_camera, const RenderRequest& request = {});

  /// As Render, reusing `out`'s buffers (no per-frame allocation).
  void RenderInto(const RenderScene& scene, const CameraIntrinsics& intrinsics,
                  const Eigen::Isometry3d& X_W_camera, const RenderRequest& request,
                  RenderOutput& out);

  const RenderConfig& config() const;
  /// Renderer/driver string reported by GL (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)").
  std::string gl_renderer() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ctcr::engine::render
