#include "experiments/selection.h"

#include <fnmatch.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <limits>
#include <stdexcept>
#include <system_error>

#include "experiments/cost.h"

namespace ctcr::experiments {

namespace {

bool AllDigits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

std::string Trim(const std::string& s) {
  std::size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  std::size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

// Parses `s`, all digits (AllDigits), into `out`; false when it does not fit a T.
template <class T>
bool ParseDigits(const std::string& s, T& out) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

std::size_t ParseIndex(const std::string& s, std::size_t n, const std::string& token) {
  std::size_t i = 0;
  if (!ParseDigits(s, i) || i >= n)
    throw std::invalid_argument("--trials: index " + s + " in '" + token + "' is out of range [0, " +
                                std::to_string(n == 0 ? 0 : n - 1) + "]");
  return i;
}

}  // namespace

std::vector<PlannedTrial> SelectTrials(const std::vector<PlannedTrial>& trials,
                                       const std::string& selection) {
  if (Trim(selection).empty()) return trials;
  std::vector<bool> keep(trials.size(), false);
  std::size_t start = 0;
  bool any_token = false;
  while (start <= selection.size()) {
    std::size_t comma = selection.find(',', start);
    if (comma == std::string::npos) comma = selection.size();
    std::string token = Trim(selection.substr(start, comma - start));
    start = comma + 1;
    if (token.empty()) continue;
    any_token = true;
    std::size_t dash = token.find('-');
    if (AllDigits(token)) {
      keep[ParseIndex(token, trials.size(), token)] = true;
    } else if (dash != std::string::npos && AllDigits(token.substr(0, dash)) &&
               AllDigits(token.substr(dash + 1))) {
      std::size_t a = ParseIndex(token.substr(0, dash), trials.size(), token);
      std::size_t b = ParseIndex(token.substr(dash + 1), trials.size(), token);
      if (a > b) throw std::invalid_argument("--trials: empty range '" + token + "'");
      for (std::size_t i = a; i <= b; ++i) keep[i] = true;
    } else {
      bool any = false;
      for (std::size_t i = 0; i < trials.size(); ++i)
        if (fnmatch(token.c_str(), trials[i].spec.trial_id.c_str(), 0) == 0) keep[i] = any = true;
      if (!any)
        throw std::invalid_argument("--trials: '" + token + "' matches no trial id of the plans");
    }
  }
  // `--trials ,` selected nothing and ran nothing, with exit status 0.
  if (!any_token)
    throw std::invalid_argument("--trials: '" + selection +
                                "' names no trial (give indices, ranges or id patterns; leave "
                                "--trials out for all)");
  std::vector<PlannedTrial> out;
  for (std::size_t i = 0; i < trials.size(); ++i)
    if (keep[i]) out.push_back(trials[i]);
  return out;
}

Shard ParseShard(const std::string& text) {
  std::size_t slash = text.find('/');
  Shard s;
  if (slash == std::string::npos || !AllDigits(text.substr(0, slash)) ||
      !AllDigits(text.substr(slash + 1)))
    throw std::invalid_argument("--shard: expected K/N with 0 <= K < N, got '" + text + "'");
  if (!ParseDigits(text.substr(0, slash), s.index) || !ParseDigits(text.substr(slash + 1), s.count))
    throw std::invalid_argument("--shard: expected K/N with 0 <= K < N <= " +
                                std::to_string(std::numeric_limits<int>::max()) + ", got '" +
                                text + "'");
  if (s.count < 1 || s.index >= s.count)
    throw std::invalid_argument("--shard: expected K/N with 0 <= K < N, got '" + text + "'");
  return s;
}

std::vector<int> AssignShards(const std::vector<double>& costs, int shard_count) {
  if (shard_count < 1)
    throw std::invalid_argument("--shard: N = " + std::to_string(shard_count) + " must be >= 1");
  std::vector<double> load(static_cast<std::size_t>(shard_count), 0.0);
  std::vector<int> shard_of(costs.size(), 0);
  for (std::size_t i : LongestFirst(costs)) {
    const auto least = std::min_element(load.begin(), load.end()) - load.begin();
    shard_of[i] = static_cast<int>(least);
    load[static_cast<std::size_t>(least)] += costs[i];
  }
  return shard_of;
}

std::vector<PlannedTrial> ApplyShard(const std::vector<PlannedTrial>& trials, const Shard& shard,
                                     const std::vector<double>& costs) {
  if (costs.size() != trials.size())
    throw std::invalid_argument("ApplyShard: " + std::to_string(costs.size()) + " costs for " +
                                std::to_string(trials.size()) + " trials");
  const std::vector<int> shard_of = AssignShards(costs, shard.count);
  std::vector<PlannedTrial> out;
  for (std::size_t i = 0; i < trials.size(); ++i)
    if (shard_of[i] == shard.index) out.push_back(trials[i]);
  return out;
}

}  // namespace ctcr::experiments
