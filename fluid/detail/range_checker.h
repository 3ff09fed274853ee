#pragma once
// Checks a parameter struct's ranges by visiting its Serialize, so the limits live in
// one place (internal to ctcr::fluid).

#include <initializer_list>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace ctcr::fluid::detail {

/// Throws std::invalid_argument "<prefix>.<key> = v is outside [lo, hi]" on the first
/// number (or array element) out of its range.
struct RangeChecker {
  const char* prefix;
  void Require(const char* key, double v, double lo, double hi) const {
    if (!(v >= lo && v <= hi))
      throw std::invalid_argument(std::string(prefix) + "." + key + " = " + std::to_string(v) +
                                  " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  template <class T>
  void operator()(const char* key, T& v, double lo, double hi, const char*) {
    if constexpr (std::is_arithmetic_v<T>) {
      Require(key, static_cast<double>(v), lo, hi);
    } else {
      for (auto e : v) Require(key, static_cast<double>(e), lo, hi);
    }
  }
  void operator()(const char*, bool&, const char*) {}
  void Choice(const char*, std::string&, std::initializer_list<const char*>, const char*) {}
  void operator()(const char*, std::string&, const char*) {}
};

}  // namespace ctcr::fluid::detail
