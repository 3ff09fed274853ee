#pragma once
// Text rows of the ctcr_fk / ctcr_ik tools: parsing and the run loops, kept
// out of main() so tests can drive them.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <iosfwd>
#include <optional>
#include <string>

#include "robot/ctcr_model.h"

namespace ctcr::robot::tools {

/// One parsed input row of n numbers.
template <int N>
struct Row {
  bool ok = false;
  Eigen::Matrix<double, N, 1> values = Eigen::Matrix<double, N, 1>::Zero();
  std::string error;  // why the row is malformed (no line number)
};

/// A ctcr_fk row: the joints (rad, mm), then optionally a tip force.
struct FkRow {
  bool ok = false;
  Eigen::Matrix<double, 6, 1> joints_rad_mm = Eigen::Matrix<double, 6, 1>::Zero();
  std::optional<Eigen::Vector3d> tip_force_N;  // base frame, at the inner tube's distal end
  std::string error;                           // why the row is malformed (no line number)
};

/// nullopt for blank lines and '#' comments; otherwise a row that says whether
/// the line held 6 or 9 finite numbers (whitespace or comma separated).
std::optional<FkRow> ParseFkRow(const std::string& line);
/// The same for ctcr_ik's rows of exactly 3 numbers.
std::optional<Row<3>> ParseTargetRow(const std::string& line);

/// What ctcr_fk prints for a row that fails (malformed, off the limits, unconverged),
/// so that output row k answers input row k.
inline constexpr const char* kFkPlaceholderRow = "nan nan nan nan nan nan nan";

/// ctcr_fk's loop: rows "alpha_i alpha_m alpha_o [rad] beta_i beta_m beta_o [mm]",
/// optionally followed by a tip force "fx fy fz [N]" in the base frame, in;
/// "x y z [mm] qw qx qy qz" out, kFkPlaceholderRow for a row that fails. Errors go
/// to `err` as "<source>:<line>: ..."; the run goes on. Blank and '#' lines give no
/// row. Returns the number of rows that failed.
int RunFk(const CtcrModel& model, std::istream& in, const std::string& source, std::ostream& out,
          std::ostream& err);

}  // namespace ctcr::robot::tools
