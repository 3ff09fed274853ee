#pragma once
// The fluid's one table interpolator (internal to ctcr::fluid): linear between samples
// t[k] at x0 + k step. Two ways to treat the ends, both kept because the tables were
// built and fitted with them and either change would move every result by an ulp or more:
//   kEndValues:     below the first sample t.front(), from the last on t.back()
//                   (the wall volume, slope and cohesion tables);
//   kLastInterval:  u clamped into [0, size - 1 - 1e-9], so the last interval's line runs
//                   to the end (the hydrostatic and friction tables, and the wall fit).
// Inside the table both give the same value, (1 - f) t[i] + f t[i + 1].

#include <algorithm>
#include <vector>

namespace ctcr::fluid::detail {

enum class TableEnds { kEndValues, kLastInterval };

/// t at fractional index u = (x - x0) / step, linear, ends as `ends` says.
inline double LerpTable(const std::vector<double>& t, double u, TableEnds ends) {
  const double last = double(t.size() - 1);
  if (ends == TableEnds::kEndValues) {
    if (u <= 0.0) return t.front();
    if (u >= last) return t.back();
  } else {
    u = std::clamp(u, 0.0, last - 1e-9);
  }
  const int i = static_cast<int>(u);
  const double f = u - i;
  return (1 - f) * t[i] + f * t[i + 1];
}

}  // namespace ctcr::fluid::detail
