#pragma once
// Suction through the inner tube.

namespace ctcr::engine {

/// Poiseuille flow through a round bore: Q = pi a^4 dp / (8 mu L), m^3/s.
/// radius_m a (m), pressure_drop_pa dp (Pa), viscosity_pa_s mu (Pa s), length_m L (m).
double PoiseuilleFlow(double radius_m, double pressure_drop_pa, double viscosity_pa_s,
                      double length_m);

}  // namespace ctcr::engine
