#include "engine/suction.h"

#include <numbers>
#include <stdexcept>

namespace ctcr::engine {

double PoiseuilleFlow(double radius_m, double pressure_drop_pa, double viscosity_pa_s,
                      double length_m) {
  if (!(radius_m > 0 && viscosity_pa_s > 0 && length_m > 0 && pressure_drop_pa >= 0))
    throw std::invalid_argument("PoiseuilleFlow: radius, viscosity and length must be > 0, dp >= 0");
  const double a2 = radius_m * radius_m;
  return std::numbers::pi * a2 * a2 * pressure_drop_pa / (8.0 * viscosity_pa_s * length_m);
}

}  // namespace ctcr::engine
