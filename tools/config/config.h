#pragma once
// Typed configuration for the whole project.
//
// A configuration struct lists its fields once, in a Serialize visitor:
//
//   struct TubeParams {
//     double length_m = 0.1;       // m
//     std::string material = "nitinol";
//     template <class A> void Serialize(A& a) {
//       a("length_m", length_m, 0.0, 1.0, "Total tube length");        // number + range
//       a.Choice("material", material, {"nitinol", "steel"}, "Alloy");  // name from a set
//     }
//     std::string Check() const { return ""; }  // optional cross-field check
//   };
//
// LoadYamlFile<T>() / LoadYamlString<T>() and Describe<T>() all walk that one list, so
// the file format and the struct cannot drift apart (Drake's Serialize idea).
// Supported fields: arithmetic numbers (with [lo, hi]), bool, std::string,
// choices, nested structs, std::vector / std::array of numbers (each element
// in [lo, hi]) and std::vector of structs. Keys that speak mm or degrees say so
// in their name; conversion to SI happens where the struct is used.
//
// Errors throw std::invalid_argument naming the file, line, key path, value
// and allowed range. No yaml-cpp type appears in this header.

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace ctcr::config {

template <class T, class A>
concept Serializable = requires(T& t, A& a) { t.Serialize(a); };

/// A parsed YAML document or sub-node (type-erased; see yaml.cpp).
class Node {
 public:
  /// @throws std::invalid_argument if the file cannot be read or parsed.
  static Node ParseFile(const std::string& path);
  /// `source` names the text in error messages (a file name or "<string>").
  static Node ParseString(const std::string& text, const std::string& source);

  bool valid() const { return impl_ != nullptr; }
  bool IsMap() const;
  bool IsSequence() const;
  bool IsScalar() const;
  bool IsNull() const;
  /// Map keys in file order.
  std::vector<std::string> Keys() const;
  /// Child of a map (invalid Node if absent).
  Node Child(const std::string& key) const;
  /// Element of a sequence.
  Node At(std::size_t i) const;
  std::size_t size() const;
  std::string Scalar() const;
  /// 1-based line in the source, 0 if unknown.
  int line() const;
  const std::string& source() const { return *source_; }

 private:
  std::shared_ptr<const void> impl_;
  std::shared_ptr<const std::string> source_;
  friend struct NodeAccess;
};

namespace detail {
bool ParseDouble(const std::string& s, double* out);
bool ParseInt(const std::string& s, long long* out);
bool ParseBool(const std::string& s, bool* out);
/// Whether lo <= i <= hi exactly (no rounding of i to a double on the way).
bool IntegerInRange(long long i, double lo, double hi);
std::string FormatNumber(double v);
std::string Join(const std::vector<std::string>& v);
[[noreturn]] void Fail(const Node& n, const std::string& key_path, const std::string& what);
}  // namespace detail

/// Reads fields from a YAML map into a struct; absent keys keep their defaults.
class Reader {
 public:
  Reader(Node node, std::string key_path) : node_(std::move(node)), path_(std::move(key_path)) {
    if (node_.valid() && !node_.IsNull() && !node_.IsMap())
      detail::Fail(node_, path_.empty() ? "<root>" : path_, "expected a map of keys");
  }

  template <class T>
    requires(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>)
  void operator()(const char* key, T& v, double lo, double hi, const char* /*desc*/) {
    Node n = Take(key);
    if (!n.valid()) return;
    v = ReadNumber<T>(n, Path(key), lo, hi);
  }
  void operator()(const char* key, bool& v, const char* /*desc*/) {
    Node n = Take(key);
    if (!n.valid()) return;
    if (!n.IsScalar() || !detail::ParseBool(n.Scalar(), &v))
      detail::Fail(n, Path(key), "expected true or false, got '" + Show(n) + "'");
  }
  void operator()(const char* key, std::string& v, const char* /*desc*/) {
    Node n = Take(key);
    if (!n.valid()) return;
    if (!n.IsScalar()) detail::Fail(n, Path(key), "expected a string");
    v = n.Scalar();
  }
  void Choice(const char* key, std::string& v, std::initializer_list<const char*> options,
              const char* /*desc*/) {
    Node n = Take(key);
    if (!n.valid()) return;
    std::vector<std::string> allowed(options.begin(), options.end());
    if (!n.IsScalar()) detail::Fail(n, Path(key), "expected one of: " + detail::Join(allowed));
    for (const auto& o : allowed)
      if (o == n.Scalar()) { v = o; return; }
    detail::Fail(n, Path(key),
                 "value '" + n.Scalar() + "' is not one of: " + detail::Join(allowed));
  }
  template <class S>
    requires Serializable<S, Reader>
  void operator()(const char* key, S& s, const char* /*desc*/) {
    Node n = Take(key);
    if (!n.valid()) return;
    ReadStruct(n, Path(key), s);
  }
  template <class S>
    requires Serializable<S, Reader>
  void operator()(const char* key, std::vector<S>& v, const char* /*desc*/) {
    Node n = Take(key);
    if (!n.valid()) return;
    if (!n.IsSequence()) detail::Fail(n, Path(key), "expected a list");
    v.assign(n.size(), S{});
    for (std::size_t i = 0; i < n.size(); ++i)
      ReadStruct(n.At(i), Path(key) + "[" + std::to_string(i) + "]", v[i]);
  }
  template <class T>
    requires std::is_arithmetic_v<T>
  void operator()(const char* key, std::vector<T>& v, double lo, double hi, const char* /*d*/) {
    Node n = Take(key);
    if (!n.valid()) return;
    if (!n.IsSequence()) detail::Fail(n, Path(key), "expected a list of numbers");
    v.resize(n.size());
    for (std::size_t i = 0; i < n.size(); ++i)
      v[i] = ReadNumber<T>(n.At(i), Path(key) + "[" + std::to_string(i) + "]", lo, hi);
  }
  template <class T, std::size_t N>
    requires std::is_arithmetic_v<T>
  void operator()(const char* key, std::array<T, N>& v, double lo, double hi, const char* /*d*/) {
    Node n = Take(key);
    if (!n.valid()) return;
    if (!n.IsSequence() || n.size() != N)
      detail::Fail(n, Path(key), "expected a list of exactly " + std::to_string(N) + " numbers");
    for (std::size_t i = 0; i < N; ++i)
      v[i] = ReadNumber<T>(n.At(i), Path(key) + "[" + std::to_string(i) + "]", lo, hi);
  }

  /// Rejects keys that no field consumed.
  void Finish() const;

  /// Loads `s` from map node `n` (key path `path` for messages), then runs
  /// `s.Check()` when the struct has one.
  template <class S>
  static void ReadStruct(const Node& n, const std::string& path, S& s) {
    Reader r(n, path);
    s.Serialize(r);
    r.Finish();
    if constexpr (requires { s.Check(); }) {
      std::string err = s.Check();
      if (!err.empty()) detail::Fail(n, path.empty() ? "<root>" : path, err);
    }
  }

 private:
  Node Take(const char* key) {
    used_.emplace_back(key);
    if (!node_.valid() || node_.IsNull()) return Node{};
    return node_.Child(key);
  }
  std::string Path(const char* key) const { return path_.empty() ? key : path_ + "." + key; }
  static std::string Show(const Node& n) { return n.IsScalar() ? n.Scalar() : "<non-scalar>"; }

  template <class T>
  static T ReadNumber(const Node& n, const std::string& path, double lo, double hi) {
    if (!n.IsScalar()) detail::Fail(n, path, "expected a number");
    const auto out_of_range = [&] {
      detail::Fail(n, path,
                   "value " + n.Scalar() + " is out of range [" + detail::FormatNumber(lo) + ", " +
                       detail::FormatNumber(hi) + "]");
    };
    if constexpr (std::is_integral_v<T>) {
      // Exact: compared and returned as the integer read, never through a double
      // (9007199254740993 became ...992 so, and passed a 2^53 bound).
      long long i = 0;
      if (!detail::ParseInt(n.Scalar(), &i))
        detail::Fail(n, path, "expected an integer, got '" + n.Scalar() + "'");
      if (!detail::IntegerInRange(i, lo, hi)) out_of_range();
      return static_cast<T>(i);
    } else {
      double d = 0.0;
      if (!detail::ParseDouble(n.Scalar(), &d))
        detail::Fail(n, path, "expected a number, got '" + n.Scalar() + "'");
      if (!(d >= lo && d <= hi)) out_of_range();
      return static_cast<T>(d);
    }
  }

  Node node_;
  std::string path_;
  std::vector<std::string> used_;
};

/// Loads a T from a YAML file; `key` selects a top-level section ("" = whole file).
/// @throws std::invalid_argument naming file, line, key path, value and range; also
/// when the file has no section `key` (its settings would silently be defaults).
template <class T>
T LoadYamlFile(const std::string& path, const std::string& key = "") {
  Node root = Node::ParseFile(path);
  T t{};
  if (key.empty()) {
    Reader::ReadStruct(root, "", t);
  } else {
    Node n = root.IsMap() ? root.Child(key) : Node{};
    if (!n.valid()) detail::Fail(root, key, "no top-level key '" + key + "' in this file");
    Reader::ReadStruct(n, key, t);
  }
  return t;
}

/// Loads a T from YAML text; `source` names it in errors.
template <class T>
T LoadYamlString(const std::string& text, const std::string& source = "<string>") {
  T t{};
  Reader::ReadStruct(Node::ParseString(text, source), "", t);
  return t;
}

/// One documented field, as Describe<T>() lists them.
struct FieldInfo {
  std::string key_path;     ///< dotted path, e.g. "tubes.inner.length_mm"
  std::string type;         ///< "number", "integer", "bool", "string", "choice", "list"
  std::string default_value;
  std::string range;        ///< "[lo, hi]" or "a | b | c" or ""
  std::string description;
};

/// Collects FieldInfo rows (`ctcr-suction describe` prints them).
class Describer {
 public:
  explicit Describer(std::string prefix = "") : prefix_(std::move(prefix)) {}
  template <class T>
    requires(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>)
  void operator()(const char* key, T& v, double lo, double hi, const char* desc) {
    rows_.push_back({Path(key), std::is_integral_v<T> ? "integer" : "number",
                     detail::FormatNumber(static_cast<double>(v)),
                     "[" + detail::FormatNumber(lo) + ", " + detail::FormatNumber(hi) + "]", desc});
  }
  void operator()(const char* key, bool& v, const char* desc) {
    rows_.push_back({Path(key), "bool", v ? "true" : "false", "", desc});
  }
  void operator()(const char* key, std::string& v, const char* desc) {
    rows_.push_back({Path(key), "string", v, "", desc});
  }
  void Choice(const char* key, std::string& v, std::initializer_list<const char*> options,
              const char* desc) {
    std::vector<std::string> o(options.begin(), options.end());
    std::string r;
    for (std::size_t i = 0; i < o.size(); ++i) r += (i ? " | " : "") + o[i];
    rows_.push_back({Path(key), "choice", v, r, desc});
  }
  template <class S>
    requires Serializable<S, Describer>
  void operator()(const char* key, S& s, const char* /*desc*/) {
    Describer d(Path(key));
    s.Serialize(d);
    rows_.insert(rows_.end(), d.rows_.begin(), d.rows_.end());
  }
  template <class S>
    requires Serializable<S, Describer>
  void operator()(const char* key, std::vector<S>& v, const char* desc) {
    rows_.push_back({Path(key), "list", std::to_string(v.size()) + " items", "", desc});
    S s{};
    Describer d(Path(key) + "[]");
    s.Serialize(d);
    rows_.insert(rows_.end(), d.rows_.begin(), d.rows_.end());
  }
  template <class C>
    requires requires(C c) { c.begin(); c.size(); typename C::value_type; } &&
             std::is_arithmetic_v<typename C::value_type>
  void operator()(const char* key, C& v, double lo, double hi, const char* desc) {
    std::string def = "[";
    std::size_t i = 0;
    for (auto x : v) def += (i++ ? ", " : "") + detail::FormatNumber(static_cast<double>(x));
    rows_.push_back({Path(key), "list", def + "]",
                     "[" + detail::FormatNumber(lo) + ", " + detail::FormatNumber(hi) + "] each",
                     desc});
  }
  const std::vector<FieldInfo>& rows() const { return rows_; }

 private:
  std::string Path(const char* key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  std::string prefix_;
  std::vector<FieldInfo> rows_;
};

/// Every field of T with its default, range and description.
template <class T>
std::vector<FieldInfo> Describe() {
  // On the heap: a T{} on the stack made GCC 12 warn that its defaulted strings may be used
  // uninitialized (a false positive of its inlined string destructors).
  const auto t = std::make_unique<T>();
  Describer d;
  t->Serialize(d);
  return d.rows();
}

}  // namespace ctcr::config
