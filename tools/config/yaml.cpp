// yaml-cpp behind the type-erased config::Node.
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include "tools/config/config.h"

namespace ctcr::config {

struct NodeAccess {
  static Node Make(YAML::Node n, std::shared_ptr<const std::string> source) {
    Node out;
    out.impl_ = std::make_shared<const YAML::Node>(std::move(n));
    out.source_ = std::move(source);
    return out;
  }
  static const YAML::Node& Y(const Node& n) { return *static_cast<const YAML::Node*>(n.impl_.get()); }
  static const std::shared_ptr<const std::string>& Source(const Node& n) { return n.source_; }
};

namespace {

// Deeper than any configuration of ours (the deepest plan key, trial.world.render.sensor.*,
// is 5 levels); the walk below and yaml-cpp's own parser recurse per level.
constexpr int kMaxNestingDepth = 64;

/// Refuses a map that holds a key twice, naming both lines (yaml-cpp keeps both, and
/// Node::Child reads the first: `sim_time_cap_s: 5` then `0` ran 5 unchecked), and
/// nesting deeper than kMaxNestingDepth. Iterative, so no depth overflows its stack.
void CheckKeysUniqueAndDepth(const YAML::Node& root, const std::string& source) {
  std::vector<std::pair<YAML::Node, int>> todo{{root, 1}};
  while (!todo.empty()) {
    auto [n, depth] = todo.back();
    todo.pop_back();
    if (!n.IsMap() && !n.IsSequence()) continue;
    if (depth > kMaxNestingDepth)
      throw std::invalid_argument(source + ":" + std::to_string(n.Mark().line + 1) +
                                  ": YAML nested deeper than " + std::to_string(kMaxNestingDepth) +
                                  " levels (no configuration key is that deep)");
    if (n.IsSequence()) {
      for (const auto& child : n) todo.emplace_back(child, depth + 1);
      continue;
    }
    std::map<std::string, int> lines;  // key -> 1-based line of its first occurrence
    for (const auto& kv : n) {
      const int line = kv.first.Mark().line + 1;
      // A key that is a map, a list or empty (`? {a: 1}: x`, `? [a]`, `: x`) names no
      // field; yaml-cpp threw YAML::TypedBadConversion for it from Keys() and Child(),
      // which no caller expects and whose message names no file (found by fuzz_plan).
      if (!kv.first.IsScalar())
        throw std::invalid_argument(source + ":" + std::to_string(line) +
                                    ": a map key must be a plain name, not " +
                                    (kv.first.IsMap()        ? "a map"
                                     : kv.first.IsSequence() ? "a list"
                                                             : "empty"));
      const auto [it, inserted] = lines.emplace(kv.first.Scalar(), line);
      if (!inserted)
        throw std::invalid_argument(source + ":" + std::to_string(line) + ": key '" +
                                    kv.first.Scalar() + "' appears twice in one map (lines " +
                                    std::to_string(it->second) + " and " +
                                    std::to_string(line) + "); keep one");
      todo.emplace_back(kv.second, depth + 1);
    }
  }
}

Node ParseWith(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {  // its own message reads "bad file"
    throw std::invalid_argument(source + ":" + std::to_string(e.mark.line + 1) +
                                ": YAML nested deeper than " + std::to_string(e.depth()) +
                                " levels, more than the parser takes (no configuration key is "
                                "that deep)");
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(source + ":" + std::to_string(e.mark.line + 1) +
                                ": YAML syntax error: " + e.msg);
  }
  CheckKeysUniqueAndDepth(root, source);
  return NodeAccess::Make(std::move(root), std::make_shared<const std::string>(source));
}
}  // namespace

Node Node::ParseFile(const std::string& path) {
  // A folder opens as a stream on Linux and then fails in basic_filebuf::underflow.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw std::invalid_argument(path + ": is a folder, not a configuration file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open configuration file");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return ParseWith(text, path);
}

Node Node::ParseString(const std::string& text, const std::string& source) {
  return ParseWith(text, source);
}

bool Node::IsMap() const { return valid() && NodeAccess::Y(*this).IsMap(); }
bool Node::IsSequence() const { return valid() && NodeAccess::Y(*this).IsSequence(); }
bool Node::IsScalar() const { return valid() && NodeAccess::Y(*this).IsScalar(); }
bool Node::IsNull() const { return valid() && NodeAccess::Y(*this).IsNull(); }

std::vector<std::string> Node::Keys() const {
  std::vector<std::string> keys;
  if (!IsMap()) return keys;
  for (const auto& kv : NodeAccess::Y(*this)) keys.push_back(kv.first.as<std::string>());
  return keys;
}

Node Node::Child(const std::string& key) const {
  if (!IsMap()) return Node{};
  for (const auto& kv : NodeAccess::Y(*this))
    if (kv.first.as<std::string>() == key) return NodeAccess::Make(kv.second, source_);
  return Node{};
}

Node Node::At(std::size_t i) const {
  if (!IsSequence() || i >= size()) return Node{};
  return NodeAccess::Make(NodeAccess::Y(*this)[i], source_);
}

std::size_t Node::size() const { return valid() ? NodeAccess::Y(*this).size() : 0; }
std::string Node::Scalar() const { return IsScalar() ? NodeAccess::Y(*this).Scalar() : ""; }
int Node::line() const { return valid() ? NodeAccess::Y(*this).Mark().line + 1 : 0; }

void Reader::Finish() const {
  if (!node_.IsMap()) return;
  for (const auto& k : node_.Keys()) {
    if (std::find(used_.begin(), used_.end(), k) != used_.end()) continue;
    detail::Fail(node_.Child(k), path_.empty() ? k : path_ + "." + k,
                 "unknown key; allowed keys here: " + detail::Join(used_));
  }
}

namespace detail {

bool ParseDouble(const std::string& s, double* out) {
  if (s.empty()) return false;
  const char* b = s.data();
  const char* e = b + s.size();
  if (*b == '+') ++b;
  auto r = std::from_chars(b, e, *out);
  if (r.ec != std::errc() || r.ptr != e) return false;
  return std::isfinite(*out);
}

bool ParseInt(const std::string& s, long long* out) {
  if (s.empty()) return false;
  const char* b = s.data();
  const char* e = b + s.size();
  if (*b == '+') ++b;
  auto r = std::from_chars(b, e, *out);
  return r.ec == std::errc() && r.ptr == e;
}

bool IntegerInRange(long long i, double lo, double hi) {
  // long double holds every long long exactly on x86-64 (64-bit significand), and
  // every double bound too.
  static_assert(std::numeric_limits<long double>::digits >= 64, "long double must hold a long long");
  const long double x = static_cast<long double>(i);
  return x >= static_cast<long double>(lo) && x <= static_cast<long double>(hi);
}

bool ParseBool(const std::string& s, bool* out) {
  if (s == "true" || s == "True" || s == "TRUE") { *out = true; return true; }
  if (s == "false" || s == "False" || s == "FALSE") { *out = false; return true; }
  return false;
}

std::string FormatNumber(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string Join(const std::vector<std::string>& v) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + v[i];
  return out;
}

void Fail(const Node& n, const std::string& key_path, const std::string& what) {
  std::string where = n.valid() ? n.source() + ":" + std::to_string(n.line()) : "<config>";
  throw std::invalid_argument(where + ": key '" + key_path + "': " + what);
}

}  // namespace detail
}  // namespace ctcr::config
