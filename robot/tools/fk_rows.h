#pragma once
// Text rows of the ctcr_fk / ctcr_ik tools: parsing and the run loops, kept
// out of main() so tests can drive them.

#include <Eigen/Core>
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

/// nullopt for blank lines and '#' comments; otherwise a Row that says whether
/// the line held exactly N finite numbers (whitespace or comma separated).
std::optional<Row<6>> ParseJointRow(const std::string& line);
std::optional<Row<3>> ParseTargetRow(const std::string& line);

/// ctcr_fk's loop: rows "alpha_i alpha_m alpha_o [rad] beta_i beta_m beta_o [mm]"
/// in, "x y z [mm] qw qx qy qz" out. Errors go to `err` as "<source>:<line>: ...";
/// the run goes on. Returns the number of rows that failed.
int RunFk(const CtcrModel& model, std::istream& in, const std::string& source, std::ostream& out,
          std::ostream& err);

}  // namespace ctcr::robot::tools
