// Poiseuille flow against its closed form and its scaling laws.
#include "engine/suction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ctcr::engine {
namespace {

// Relative tolerance for a closed form evaluated in double precision.
constexpr double kRelTol = 1e-12;

TEST(Suction, PoiseuilleMatchesTheClosedForm) {
  // Inner tube bore 0.8 mm, 20 kPa, blood 3.5 mPa s, 139 mm:
  // Q = pi (0.4e-3)^4 2e4 / (8 3.5e-3 0.139) = 4.1328e-7 m^3/s (0.41 mL/s).
  const double q = PoiseuilleFlow(0.4e-3, 2e4, 3.5e-3, 0.139);
  const double expected = std::numbers::pi * std::pow(0.4e-3, 4) * 2e4 / (8 * 3.5e-3 * 0.139);
  EXPECT_NEAR(q, expected, kRelTol * expected);
  EXPECT_NEAR(q, 4.1328e-7, 1e-11);  // the hand value above, to its 5 digits
}

TEST(Suction, ScalesWithRadiusToTheFourth) {
  const double q1 = PoiseuilleFlow(1e-3, 1e4, 1e-3, 0.1);
  const double q2 = PoiseuilleFlow(2e-3, 1e4, 1e-3, 0.1);
  EXPECT_NEAR(q2 / q1, 16.0, 16.0 * kRelTol);
  EXPECT_NEAR(PoiseuilleFlow(1e-3, 2e4, 1e-3, 0.1) / q1, 2.0, 2.0 * kRelTol);
  EXPECT_NEAR(PoiseuilleFlow(1e-3, 1e4, 1e-3, 0.2) / q1, 0.5, 0.5 * kRelTol);
}

TEST(Suction, RejectsNonPhysicalInput) {
  EXPECT_THROW(PoiseuilleFlow(0.0, 1e4, 1e-3, 0.1), std::invalid_argument);
  EXPECT_THROW(PoiseuilleFlow(1e-3, -1.0, 1e-3, 0.1), std::invalid_argument);
  EXPECT_THROW(PoiseuilleFlow(1e-3, 1e4, 0.0, 0.1), std::invalid_argument);
}

}  // namespace
}  // namespace ctcr::engine
