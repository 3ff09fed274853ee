#include "robot/tools/fk_rows.h"

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <istream>
#include <ostream>
#include <vector>

#include "robot/joint_limits.h"
#include "robot/kinematics.h"

namespace ctcr::robot::tools {

namespace {

template <int N>
std::optional<Row<N>> ParseRow(const std::string& line) {
  std::string s = line;
  for (char& c : s)
    if (c == ',' || c == '\t' || c == '\r') c = ' ';
  const auto first = s.find_first_not_of(' ');
  if (first == std::string::npos || s[first] == '#') return std::nullopt;
  Row<N> row;
  std::vector<std::string> tokens;
  for (std::size_t i = first; i < s.size();) {
    const auto j = s.find(' ', i);
    const auto end = j == std::string::npos ? s.size() : j;
    if (end > i) tokens.push_back(s.substr(i, end - i));
    i = end + 1;
  }
  if (tokens.size() != static_cast<std::size_t>(N)) {
    row.error = "expected " + std::to_string(N) + " numbers, got " + std::to_string(tokens.size());
    return row;
  }
  for (int k = 0; k < N; ++k) {
    const char* b = tokens[k].c_str();
    char* e = nullptr;
    const double v = std::strtod(b, &e);
    if (e == b || *e != '\0' || !std::isfinite(v)) {
      row.error = "field " + std::to_string(k + 1) + " ('" + tokens[k] + "') is not a finite number";
      return row;
    }
    row.values[k] = v;
  }
  row.ok = true;
  return row;
}

}  // namespace

std::optional<Row<6>> ParseJointRow(const std::string& line) { return ParseRow<6>(line); }
std::optional<Row<3>> ParseTargetRow(const std::string& line) { return ParseRow<3>(line); }

int RunFk(const CtcrModel& model, std::istream& in, const std::string& source, std::ostream& out,
          std::ostream& err) {
  int failed = 0;
  std::string line;
  FkState state;  // rows are often a path: warm starts help
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    const auto row = ParseJointRow(line);
    if (!row) continue;
    const std::string where = source + ":" + std::to_string(line_no) + ": ";
    if (!row->ok) {
      err << where << row->error << " (want: alpha_inner alpha_middle alpha_outer [rad] "
          << "beta_inner beta_middle beta_outer [mm])\n";
      ++failed;
      continue;
    }
    const Joints q = JointsFromRadMm(row->values);
    if (!IsValid(model, q, 1e-9)) {
      err << where << "joints violate the limits (beta_inner <= beta_middle <= beta_outer <= 0 <= "
          << "end_outer <= end_middle <= end_inner, strokes, alpha range)\n";
      ++failed;
      continue;
    }
    const FkResult fk = SolveFk(model, q, &state, FkOutput::kTipOnly);
    if (!fk.converged) {
      err << where << "forward kinematics did not converge (residual " << fk.residual << " 1/m)\n";
      ++failed;
      continue;
    }
    const Eigen::Vector3d p_mm = fk.X_B_tip.translation() * 1e3;
    Eigen::Quaterniond quat(fk.X_B_tip.linear());
    if (quat.w() < 0) quat.coeffs() *= -1.0;  // one sign for each rotation
    char buf[256];
    std::snprintf(buf, sizeof buf, "%.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", p_mm.x(), p_mm.y(), p_mm.z(),
                  quat.w(), quat.x(), quat.y(), quat.z());
    out << buf;
  }
  return failed;
}

}  // namespace ctcr::robot::tools
