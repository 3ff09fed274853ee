#pragma once
// Tube-set description as it appears in configuration files (mm, GPa, 1/mm).
// Defaults are Table I of the source paper (ctcr-conventions.md). CtcrModel
// converts everything to SI once; nothing else reads these fields.

#include <array>
#include <cmath>
#include <numbers>
#include <string>

namespace ctcr::robot {

/// One tube. Straight section proximal, curved section distal.
struct TubeParams {
  double straight_length_mm = 0.0;   // L^s, mm
  double curved_length_mm = 0.0;     // L^c, mm
  double kappa_per_mm = 0.0;         // precurvature of the curved section, 1/mm
  double od_mm = 1.0;                // outer diameter, mm
  double id_mm = 0.5;                // inner diameter, mm
  double youngs_modulus_GPa = 58.0;  // GPa
  double poisson_ratio = 0.3;        // G = E / (2 (1 + nu))
  double stroke_mm = 1000.0;         // actuator stroke: beta >= -stroke_mm

  template <class A>
  void Serialize(A& a) {
    a("straight_length_mm", straight_length_mm, 0.0, 2000.0, "Straight (proximal) length L^s in mm");
    a("curved_length_mm", curved_length_mm, 0.0, 2000.0, "Precurved (distal) length L^c in mm");
    a("kappa_per_mm", kappa_per_mm, 0.0, 1.0, "Precurvature of the curved section in 1/mm");
    a("od_mm", od_mm, 1e-3, 50.0, "Outer diameter in mm");
    a("id_mm", id_mm, 0.0, 50.0, "Inner diameter in mm");
    a("youngs_modulus_GPa", youngs_modulus_GPa, 1e-9, 1000.0, "Young's modulus in GPa");
    // Lower bound just above -1 so a test can make torsion (G) arbitrarily stiff.
    a("poisson_ratio", poisson_ratio, -0.99999999, 0.5, "Poisson ratio; G = E / (2 (1 + nu))");
    a("stroke_mm", stroke_mm, 0.0, 5000.0,
      "Actuator stroke: the proximal end may retract to beta = -stroke_mm");
  }
  double length_mm() const { return straight_length_mm + curved_length_mm; }
  std::string Check() const {
    if (!(id_mm < od_mm)) return "id_mm must be smaller than od_mm";
    if (!(length_mm() > 0.0)) return "tube length (straight_length_mm + curved_length_mm) must be > 0";
    return "";
  }
};

/// The three tubes plus the actuation unit's limits and home pose.
struct TubeSet {
  TubeParams inner{80.1, 58.9, 0.0066, 1.20, 0.80, 58.0, 0.3, 1000.0};
  TubeParams middle{33.5, 48.5, 0.0087, 2.00, 1.80, 58.0, 0.3, 1000.0};
  TubeParams outer{42.0, 0.0, 0.0, 3.04, 2.30, 200.0, 0.3, 1000.0};
  // Rotation range of every tube (rad). Rotations are periodic; the range is
  // wide (two turns each way) because IK pinned at +-2 pi fails to reach ~1.5%
  // of targets that it reaches with room to turn (0.75% at +-4 pi).
  double alpha_min_rad = -4.0 * std::numbers::pi;
  double alpha_max_rad = 4.0 * std::numbers::pi;
  std::array<double, 3> home_alpha_rad{0.0, 0.0, 0.0};      // inner, middle, outer
  std::array<double, 3> home_beta_mm{-40.0, -20.0, 0.0};    // inner, middle, outer

  template <class A>
  void Serialize(A& a) {
    a("inner", inner, "Innermost tube");
    a("middle", middle, "Middle tube");
    a("outer", outer, "Outer tube");
    a("alpha_min_rad", alpha_min_rad, -100.0, 100.0, "Lowest tube rotation in rad");
    a("alpha_max_rad", alpha_max_rad, -100.0, 100.0, "Highest tube rotation in rad");
    a("home_alpha_rad", home_alpha_rad, -100.0, 100.0, "Home rotations (inner, middle, outer) in rad");
    a("home_beta_mm", home_beta_mm, -5000.0, 0.0, "Home translations (inner, middle, outer) in mm");
  }
  /// Cross-field checks: nesting of lengths and strokes so the joint space is
  /// not empty, the alpha range, and a valid home pose.
  std::string Check() const {
    if (!(alpha_min_rad < alpha_max_rad)) return "alpha_min_rad must be < alpha_max_rad";
    if (!(inner.length_mm() >= middle.length_mm() && middle.length_mm() >= outer.length_mm()))
      return "tube lengths must satisfy inner >= middle >= outer";
    if (!(inner.stroke_mm >= middle.stroke_mm && middle.stroke_mm >= outer.stroke_mm))
      return "strokes must satisfy inner.stroke_mm >= middle.stroke_mm >= outer.stroke_mm";
    for (double a : home_alpha_rad)
      if (a < alpha_min_rad || a > alpha_max_rad) return "home_alpha_rad outside [alpha_min_rad, alpha_max_rad]";
    const auto& b = home_beta_mm;
    const double e_i = b[0] + inner.length_mm(), e_m = b[1] + middle.length_mm(),
                 e_o = b[2] + outer.length_mm();
    constexpr double kTolMm = 1e-9;  // round-off of values read from text
    if (!(b[0] <= b[1] + kTolMm && b[1] <= b[2] + kTolMm && b[2] <= kTolMm && e_o >= -kTolMm &&
          e_o <= e_m + kTolMm && e_m <= e_i + kTolMm))
      return "home_beta_mm violates beta_inner <= beta_middle <= beta_outer <= 0 <= end_outer <= "
             "end_middle <= end_inner";
    if (-b[0] > inner.stroke_mm || -b[1] > middle.stroke_mm || -b[2] > outer.stroke_mm)
      return "home_beta_mm exceeds a tube's stroke_mm";
    return "";
  }
};

}  // namespace ctcr::robot
