#include "robot/tools/fk_rows.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <istream>
#include <ostream>
#include <vector>

#include "robot/joint_limits.h"
#include "robot/kinematics.h"
#include "robot/statics.h"

namespace ctcr::robot::tools {

namespace {

// nullopt for blank lines and '#' comments, else the whitespace- or
// comma-separated fields.
std::optional<std::vector<std::string>> Fields(const std::string& line) {
  std::string s = line;
  for (char& c : s)
    if (c == ',' || c == '\t' || c == '\r') c = ' ';
  const auto first = s.find_first_not_of(' ');
  if (first == std::string::npos || s[first] == '#') return std::nullopt;
  std::vector<std::string> tokens;
  for (std::size_t i = first; i < s.size();) {
    const auto j = s.find(' ', i);
    const auto end = j == std::string::npos ? s.size() : j;
    if (end > i) tokens.push_back(s.substr(i, end - i));
    i = end + 1;
  }
  return tokens;
}

// The fields as finite numbers; "" on success, else why not.
std::string Numbers(const std::vector<std::string>& tokens, std::vector<double>* values) {
  values->clear();
  for (std::size_t k = 0; k < tokens.size(); ++k) {
    const char* b = tokens[k].c_str();
    char* e = nullptr;
    const double v = std::strtod(b, &e);
    if (e == b || *e != '\0' || !std::isfinite(v))
      return "field " + std::to_string(k + 1) + " ('" + tokens[k] + "') is not a finite number";
    values->push_back(v);
  }
  return "";
}

std::string CountError(const std::string& expected, std::size_t got) {
  return "expected " + expected + " numbers, got " + std::to_string(got);
}

}  // namespace

namespace {

// The line's numbers when it holds one of `counts` finite ones; nullopt for blank
// lines and comments; `error` says why not otherwise.
std::optional<std::vector<double>> ParseCounted(const std::string& line, std::initializer_list<std::size_t> counts,
                                                const std::string& expected, std::string* error) {
  const auto tokens = Fields(line);
  if (!tokens) return std::nullopt;
  std::vector<double> v;
  if (std::find(counts.begin(), counts.end(), tokens->size()) == counts.end())
    *error = CountError(expected, tokens->size());
  else
    *error = Numbers(*tokens, &v);
  return v;
}

}  // namespace

std::optional<FkRow> ParseFkRow(const std::string& line) {
  FkRow row;
  const auto v = ParseCounted(line, {6, 9}, "6 or 9", &row.error);
  if (!v) return std::nullopt;
  if (!row.error.empty()) return row;
  for (int k = 0; k < 6; ++k) row.joints_rad_mm[k] = (*v)[k];
  if (v->size() == 9) row.tip_force_N = Eigen::Vector3d((*v)[6], (*v)[7], (*v)[8]);
  row.ok = true;
  return row;
}

std::optional<Row<3>> ParseTargetRow(const std::string& line) {
  Row<3> row;
  const auto v = ParseCounted(line, {3}, "3", &row.error);
  if (!v) return std::nullopt;
  if (!row.error.empty()) return row;
  for (int k = 0; k < 3; ++k) row.values[k] = (*v)[k];
  row.ok = true;
  return row;
}

int RunFk(const CtcrModel& model, std::istream& in, const std::string& source, std::ostream& out,
          std::ostream& err) {
  int failed = 0;
  std::string line;
  FkState state;          // rows are often a path: warm starts help
  StaticsState loaded;    // the same for rows with a tip force
  // Output row k answers input row k: a row that fails prints a placeholder.
  const auto fail = [&]() {
    out << kFkPlaceholderRow << "\n";
    ++failed;
  };
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    const auto row = ParseFkRow(line);
    if (!row) continue;
    const std::string where = source + ":" + std::to_string(line_no) + ": ";
    if (!row->ok) {
      err << where << row->error << " (want: alpha_inner alpha_middle alpha_outer [rad] "
          << "beta_inner beta_middle beta_outer [mm], optionally then a tip force fx fy fz [N])\n";
      fail();
      continue;
    }
    const Joints q = JointsFromRadMm(row->joints_rad_mm);
    if (!IsValid(model, q, 1e-9)) {
      err << where << "joints violate the limits (beta_inner <= beta_middle <= beta_outer <= 0 <= "
          << "end_outer <= end_middle <= end_inner, strokes, alpha range)\n";
      fail();
      continue;
    }
    Eigen::Isometry3d X_B_tip;
    if (row->tip_force_N) {
      const StaticsResult st = SolveStatics(model, q, {{TipArcLength(model, q), *row->tip_force_N}}, &loaded,
                                            FkOutput::kTipOnly);
      if (!st.converged) {
        err << where << "loaded statics did not converge: " << st.failure << "\n";
        fail();
        continue;
      }
      X_B_tip = st.X_B_tip;
    } else {
      const FkResult fk = SolveFk(model, q, &state, FkOutput::kTipOnly);
      if (!fk.converged) {
        err << where << "forward kinematics did not converge (residual " << fk.residual << " 1/m)\n";
        fail();
        continue;
      }
      X_B_tip = fk.X_B_tip;
    }
    const Eigen::Vector3d p_mm = X_B_tip.translation() * 1e3;
    Eigen::Quaterniond quat(X_B_tip.linear());
    if (quat.w() < 0) quat.coeffs() *= -1.0;  // one sign for each rotation
    char buf[256];
    std::snprintf(buf, sizeof buf, "%.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", p_mm.x(), p_mm.y(), p_mm.z(),
                  quat.w(), quat.x(), quat.y(), quat.z());
    out << buf;
  }
  return failed;
}

}  // namespace ctcr::robot::tools
