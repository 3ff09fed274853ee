#include "engine/tube_body.h"

namespace ctcr::engine {

CollisionTube ToCollisionTube(robot::TubeId id) {
  switch (id) {
    case robot::TubeId::kInner: return CollisionTube::kInner;
    case robot::TubeId::kMiddle: return CollisionTube::kMiddle;
    case robot::TubeId::kOuter: return CollisionTube::kOuter;
  }
  return CollisionTube::kOuter;
}

TubeBodyState MakeTubeBody(const std::vector<robot::BackbonePoint>& backbone,
                           const Eigen::Isometry3d& X_W_B) {
  TubeBodyState body;
  body.p_W.reserve(backbone.size());
  for (const auto& bp : backbone) {
    // Transition points repeat an arc length; keep one point per s.
    if (!body.s_m.empty() && bp.s_m - body.s_m.back() < 1e-9) {
      if (!body.radius_m.empty()) {
        body.radius_m.back() = bp.outer_radius_m;
        body.tube.back() = bp.outermost;
      }
      continue;
    }
    if (!body.p_W.empty()) {
      body.radius_m.push_back(bp.outer_radius_m);
      body.tube.push_back(bp.outermost);
    }
    body.p_W.push_back(X_W_B * bp.p_B);
    body.s_m.push_back(bp.s_m);
  }
  return body;
}

std::vector<TubeCapsule> CollisionCapsules(const TubeBodyState& body) {
  std::vector<TubeCapsule> out(body.radius_m.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i].p_W_a = body.p_W[i];
    out[i].p_W_b = body.p_W[i + 1];
    out[i].radius_m = body.radius_m[i];
    out[i].tube = ToCollisionTube(body.tube[i]);
    out[i].s0_m = body.s_m[i];
    out[i].s1_m = body.s_m[i + 1];
  }
  return out;
}

std::vector<fluid::Capsule> FluidCapsules(const TubeBodyState& body, const TubeBodyState* previous,
                                          double dt_s) {
  std::vector<fluid::Capsule> out(body.radius_m.size());
  const bool has_prev = previous && previous->p_W.size() == body.p_W.size() && dt_s > 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i].a_W = body.p_W[i];
    out[i].b_W = body.p_W[i + 1];
    out[i].radius_m = body.radius_m[i];
    if (has_prev) {
      const Eigen::Vector3d mid = 0.5 * (body.p_W[i] + body.p_W[i + 1]);
      const Eigen::Vector3d mid0 = 0.5 * (previous->p_W[i] + previous->p_W[i + 1]);
      out[i].v_W = (mid - mid0) / dt_s;
    }
  }
  return out;
}

render::TubeBody RenderTubeBody(const TubeBodyState& body) {
  render::TubeBody out;
  out.p_W_backbone = body.p_W;
  out.radius_m = body.radius_m;
  return out;
}

}  // namespace ctcr::engine
