// yaml-cpp behind the type-erased config::Node.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>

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
Node ParseWith(const std::string& text, const std::string& source) {
  try {
    return NodeAccess::Make(YAML::Load(text), std::make_shared<const std::string>(source));
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(source + ":" + std::to_string(e.mark.line + 1) +
                                ": YAML syntax error: " + e.msg);
  }
}
}  // namespace

Node Node::ParseFile(const std::string& path) {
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
