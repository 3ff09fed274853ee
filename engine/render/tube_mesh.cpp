#include "engine/render/tube_mesh.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ctcr::engine::render::detail {
namespace {
constexpr double kMinSegment_m = 1e-9;  // shorter segments carry no direction
}

void AppendTubeMesh(const TubeBody& body, int sides, TubeMesh& mesh) {
  const auto& p = body.p_W_backbone;
  const std::size_t n_points = p.size();
  if (n_points < 2) return;
  if (body.radius_m.size() != n_points - 1)
    throw std::invalid_argument("RenderScene.tubes: radius_m has " +
                                std::to_string(body.radius_m.size()) + " entries, expected " +
                                std::to_string(n_points - 1) + " (one per segment)");
  for (std::size_t i = 0; i < n_points; ++i)
    if (!p[i].allFinite())
      throw std::invalid_argument("RenderScene.tubes: p_W_backbone[" + std::to_string(i) +
                                  "] is not finite");
  for (std::size_t i = 0; i + 1 < n_points; ++i)
    if (!(body.radius_m[i] > 0.0) || !std::isfinite(body.radius_m[i]))
      throw std::invalid_argument("RenderScene.tubes: radius_m[" + std::to_string(i) +
                                  "] = " + std::to_string(body.radius_m[i]) + " must be > 0");

  // Segment directions (a zero-length one inherits its neighbour's).
  std::vector<Eigen::Vector3d> d(n_points - 1, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i + 1 < n_points; ++i) {
    Eigen::Vector3d e = p[i + 1] - p[i];
    if (e.norm() > kMinSegment_m) d[i] = e.normalized();
  }
  for (std::size_t i = 1; i < d.size(); ++i)
    if (d[i].isZero()) d[i] = d[i - 1];
  for (std::size_t i = d.size() - 1; i-- > 0;)
    if (d[i].isZero()) d[i] = d[i + 1];
  if (d[0].isZero()) return;  // every point coincides

  std::vector<Eigen::Vector3d> t(n_points);
  t[0] = d[0];
  t[n_points - 1] = d.back();
  for (std::size_t j = 1; j + 1 < n_points; ++j) {
    Eigen::Vector3d m = d[j - 1] + d[j];
    t[j] = m.norm() > 1e-9 ? m.normalized() : d[j];
  }
  // Arc length from the tip.
  std::vector<double> s(n_points, 0.0);
  for (std::size_t j = n_points - 1; j-- > 0;) s[j] = s[j + 1] + (p[j + 1] - p[j]).norm();
  // Frames by projecting the previous normal (parallel transport for smooth curves).
  std::vector<Eigen::Vector3d> nrm(n_points), bin(n_points);
  Eigen::Vector3d a = std::abs(t[0].x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  nrm[0] = t[0].cross(a).normalized();
  for (std::size_t j = 1; j < n_points; ++j) {
    Eigen::Vector3d q = nrm[j - 1] - nrm[j - 1].dot(t[j]) * t[j];
    nrm[j] = q.norm() > 1e-9 ? q.normalized() : t[j].unitOrthogonal();
  }
  for (std::size_t j = 0; j < n_points; ++j) bin[j] = t[j].cross(nrm[j]);

  auto push = [&](const Eigen::Vector3d& pos, const Eigen::Vector3d& normal, double arc) {
    const std::uint32_t id =
        static_cast<std::uint32_t>(mesh.vertices.size() / TubeMesh::kFloatsPerVertex);
    for (double v : {pos.x(), pos.y(), pos.z(), normal.x(), normal.y(), normal.z(), arc})
      mesh.vertices.push_back(static_cast<float>(v));
    return id;
  };
  auto ring = [&](std::size_t j, double r, const Eigen::Vector3d* flat_normal) {
    const std::uint32_t first = static_cast<std::uint32_t>(mesh.vertices.size() / 7);
    for (int k = 0; k < sides; ++k) {
      const double ang = 2.0 * M_PI * k / sides;
      Eigen::Vector3d radial = std::cos(ang) * nrm[j] + std::sin(ang) * bin[j];
      push(p[j] + r * radial, flat_normal ? *flat_normal : radial, s[j]);
    }
    return first;
  };
  auto band = [&](std::uint32_t r0, std::uint32_t r1) {
    for (int k = 0; k < sides; ++k) {
      const std::uint32_t k1 = static_cast<std::uint32_t>((k + 1) % sides);
      mesh.indices.insert(mesh.indices.end(), {r0 + k, r1 + k, r1 + k1, r0 + k, r1 + k1, r0 + k1});
    }
  };
  auto disc = [&](std::size_t j, double r, const Eigen::Vector3d& normal) {
    const std::uint32_t centre = push(p[j], normal, s[j]);
    const std::uint32_t rim = ring(j, r, &normal);
    for (int k = 0; k < sides; ++k)
      mesh.indices.insert(mesh.indices.end(),
                          {centre, rim + k, rim + static_cast<std::uint32_t>((k + 1) % sides)});
  };

  for (std::size_t i = 0; i + 1 < n_points; ++i) {
    const double r = body.radius_m[i];
    band(ring(i, r, nullptr), ring(i + 1, r, nullptr));
    if (i + 2 < n_points && body.radius_m[i + 1] != r) {  // step between tubes
      const Eigen::Vector3d face = body.radius_m[i + 1] < r ? t[i + 1] : Eigen::Vector3d(-t[i + 1]);
      band(ring(i + 1, r, &face), ring(i + 1, body.radius_m[i + 1], &face));
    }
  }
  disc(0, body.radius_m.front(), -t[0]);
  disc(n_points - 1, body.radius_m.back(), t[n_points - 1]);
}

}  // namespace ctcr::engine::render::detail
