#include "robot/detail/backbone.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace ctcr::robot::detail {

void SampleBackbone(const CtcrModel& model, const Segment* segments, int n_segments, double s_tip,
                    const std::vector<Node>& nodes, std::vector<BackbonePoint>* out) {
  const double spacing_m = model.fk_options().backbone_spacing_mm * 1e-3;
  out->clear();
  out->reserve(static_cast<std::size_t>(s_tip / spacing_m) + nodes.size() + 2);
  auto radius_of = [&](int seg, TubeId* id) {
    const int i = n_segments > 0 ? segments[seg].outermost : 2;
    *id = static_cast<TubeId>(i);
    return model.tube(i).outer_radius_m;
  };
  // RK4 drifts from orthonormality by ~1e-7 over a long step: hand out
  // rotations rebuilt from unit quaternions.
  Eigen::Quaterniond qa(nodes[0].R);
  qa.normalize();
  BackbonePoint bp;
  bp.s_m = nodes[0].s;
  bp.p_B = nodes[0].p;
  bp.R_B = qa.toRotationMatrix();
  bp.outer_radius_m = radius_of(0, &bp.outermost);
  out->push_back(bp);
  for (std::size_t k = 1; k < nodes.size(); ++k) {
    const Node& a = nodes[k - 1];
    const Node& b = nodes[k];
    const double h = b.s - a.s;
    TubeId id;
    const double r = radius_of(b.segment, &id);
    const int m = std::max(1, static_cast<int>(std::ceil(h / spacing_m - 1e-9)));
    Eigen::Quaterniond qb(b.R);
    qb.normalize();
    if (qa.dot(qb) < 0) qb.coeffs() *= -1.0;  // shortest slerp
    const Eigen::Vector3d ta = a.R.col(2), tb = b.R.col(2);
    for (int j = 1; j < m; ++j) {
      const double t = static_cast<double>(j) / m;
      const double t2 = t * t, t3 = t2 * t;
      bp.s_m = a.s + t * h;
      bp.p_B = (2 * t3 - 3 * t2 + 1) * a.p + (t3 - 2 * t2 + t) * h * ta + (-2 * t3 + 3 * t2) * b.p +
               (t3 - t2) * h * tb;
      bp.R_B = qa.slerp(t, qb).toRotationMatrix();
      bp.outer_radius_m = r;
      bp.outermost = id;
      out->push_back(bp);
    }
    bp.s_m = b.s;
    bp.p_B = b.p;
    bp.R_B = qb.toRotationMatrix();
    bp.outer_radius_m = r;
    bp.outermost = id;
    out->push_back(bp);
    qa = qb;
  }
}


}  // namespace ctcr::robot::detail
