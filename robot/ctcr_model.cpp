#include "robot/ctcr_model.h"

#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>

namespace ctcr::robot {

const char* ToString(TubeId id) {
  switch (id) {
    case TubeId::kInner: return "inner";
    case TubeId::kMiddle: return "middle";
    case TubeId::kOuter: return "outer";
  }
  return "unknown";
}

namespace {

constexpr double kMmToM = 1e-3;

TubeSI ToSI(const TubeParams& t, const char* name) {
  std::string err = t.Check();
  if (!err.empty()) throw std::invalid_argument(std::string("tube ") + name + ": " + err);
  TubeSI s{};
  s.straight_length_m = t.straight_length_mm * kMmToM;
  s.curved_length_m = t.curved_length_mm * kMmToM;
  s.length_m = s.straight_length_m + s.curved_length_m;
  s.kappa_per_m = t.kappa_per_mm / kMmToM;
  const double E = t.youngs_modulus_GPa * 1e9;          // Pa
  const double G = E / (2.0 * (1.0 + t.poisson_ratio));  // Pa
  const double od = t.od_mm * kMmToM, id = t.id_mm * kMmToM;
  const double I = std::numbers::pi * (std::pow(od, 4) - std::pow(id, 4)) / 64.0;  // m^4
  s.EI_Nm2 = E * I;
  s.GJ_Nm2 = G * 2.0 * I;
  s.outer_radius_m = 0.5 * od;
  s.stroke_m = t.stroke_mm * kMmToM;
  return s;
}

struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void Add(double v) {
    unsigned char b[sizeof(double)];
    std::memcpy(b, &v, sizeof v);
    for (unsigned char c : b) { h ^= c; h *= 1099511628211ull; }
  }
};

}  // namespace

CtcrModel::CtcrModel(const TubeSet& tubes, const FkOptions& fk) : params_(tubes), fk_(fk) {
  std::string err = tubes.Check();
  if (!err.empty()) throw std::invalid_argument("tube set: " + err);
  if (!(fk.max_step_mm > 0.0) || !(fk.backbone_spacing_mm > 0.0) || !(fk.residual_tol_per_m > 0.0) ||
      fk.max_newton_iterations < 1)
    throw std::invalid_argument("fk options: max_step_mm, backbone_spacing_mm, residual_tol_per_m "
                                "must be > 0 and max_newton_iterations >= 1");
  tubes_[0] = ToSI(tubes.inner, "inner");
  tubes_[1] = ToSI(tubes.middle, "middle");
  tubes_[2] = ToSI(tubes.outer, "outer");
  Fnv f;
  for (const TubeParams* t : {&tubes.inner, &tubes.middle, &tubes.outer}) {
    for (double v : {t->straight_length_mm, t->curved_length_mm, t->kappa_per_mm, t->od_mm, t->id_mm,
                     t->youngs_modulus_GPa, t->poisson_ratio, t->stroke_mm})
      f.Add(v);
  }
  f.Add(tubes.alpha_min_rad);
  f.Add(tubes.alpha_max_rad);
  f.Add(fk.max_step_mm);
  f.Add(fk.residual_tol_per_m);
  f.Add(static_cast<double>(fk.max_newton_iterations));
  hash_ = f.h;
}

Joints CtcrModel::Home() const {
  Joints q;
  for (int i = 0; i < 3; ++i) {
    q[i] = params_.home_alpha_rad[i];
    q[3 + i] = params_.home_beta_mm[i] * kMmToM;
  }
  return q;
}

Joints JointsFromRadMm(const Eigen::Matrix<double, 6, 1>& q_rad_mm) {
  Joints q = q_rad_mm;
  q.tail<3>() *= kMmToM;
  return q;
}

Eigen::Matrix<double, 6, 1> JointsToRadMm(const Joints& q) {
  Eigen::Matrix<double, 6, 1> out = q;
  out.tail<3>() /= kMmToM;
  return out;
}

}  // namespace ctcr::robot
