#pragma once
// One validating loader for every parameter struct in the project.
//
// A parameter struct keeps its defaults in-class, each with a one-line comment (unit, source), and
// describes its fields once in a visit() member:
//
//   struct KcfParams {
//     double loss_threshold = 0.17;  // response peak under which the target is lost; seed 000 III-B
//     template <class V> void visit(V& v) {
//       v.field("loss_threshold", loss_threshold, 0.0, 1.0);
//     }
//   };
//
// load_params<KcfParams>(yaml_node, "config.yaml") then reads every key present, keeps defaults for
// the others, and rejects unknown keys, wrong types and out-of-range values with a message naming the
// source, the key path and the allowed range. dump_params() writes the effective values back.

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "skytrack/core/result.hpp"

namespace skytrack {

namespace params_detail {

template <class T>
std::string to_text(const T& v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

template <class T>
struct is_vector : std::false_type {};
template <class T, class A>
struct is_vector<std::vector<T, A>> : std::true_type {};

}  // namespace params_detail

// Reads fields from a YAML map; collects every error instead of stopping at the first.
class ParamReader {
 public:
  ParamReader(YAML::Node node, std::string source, std::string prefix = "")
      : node_(std::move(node)), source_(std::move(source)), prefix_(std::move(prefix)) {}

  // Numeric field with an inclusive allowed range.
  template <class T>
  void field(const char* key, T& value, T lo, T hi) {
    static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
    seen_.insert(key);
    const YAML::Node n = lookup(key);
    if (!n) return;
    T parsed{};
    try {
      parsed = n.as<T>();
    } catch (const YAML::Exception&) {
      add_error(key, "expected a " + std::string(std::is_integral_v<T> ? "integer" : "number") + ", got '" +
                         scalar_text(n) + "'");
      return;
    }
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(parsed)) {
        add_error(key, "must be finite");
        return;
      }
    }
    if (parsed < lo || parsed > hi) {
      add_error(key, params_detail::to_text(parsed) + " is outside the allowed range [" + params_detail::to_text(lo) +
                         ", " + params_detail::to_text(hi) + "]");
      return;
    }
    value = parsed;
  }

  void field(const char* key, bool& value) {
    seen_.insert(key);
    const YAML::Node n = lookup(key);
    if (!n) return;
    try {
      value = n.as<bool>();
    } catch (const YAML::Exception&) {
      add_error(key, "expected true or false, got '" + scalar_text(n) + "'");
    }
  }

  void field(const char* key, std::string& value) {
    seen_.insert(key);
    const YAML::Node n = lookup(key);
    if (!n) return;
    if (!n.IsScalar()) {
      add_error(key, "expected a string");
      return;
    }
    value = n.as<std::string>();
  }

  // Enumerated field written as one of the given names.
  template <class E>
  void choice(const char* key, E& value, const std::vector<std::pair<std::string, E>>& options) {
    seen_.insert(key);
    const YAML::Node n = lookup(key);
    if (!n) return;
    const std::string text = n.IsScalar() ? n.as<std::string>() : std::string("<not a scalar>");
    for (const auto& [name, e] : options) {
      if (name == text) {
        value = e;
        return;
      }
    }
    std::string allowed;
    for (const auto& [name, e] : options) allowed += (allowed.empty() ? "" : ", ") + name;
    add_error(key, "'" + text + "' is not one of: " + allowed);
  }

  // List of numbers, each within [lo, hi].
  template <class T>
  void field(const char* key, std::vector<T>& value, T lo, T hi) {
    seen_.insert(key);
    const YAML::Node n = lookup(key);
    if (!n) return;
    if (!n.IsSequence()) {
      add_error(key, "expected a list");
      return;
    }
    std::vector<T> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      T v{};
      try {
        v = n[i].as<T>();
      } catch (const YAML::Exception&) {
        add_error(key, "element " + std::to_string(i) + " is not a number");
        return;
      }
      if (v < lo || v > hi) {
        add_error(key, "element " + std::to_string(i) + " = " + params_detail::to_text(v) +
                           " is outside the allowed range [" + params_detail::to_text(lo) + ", " +
                           params_detail::to_text(hi) + "]");
        return;
      }
      out.push_back(v);
    }
    value = std::move(out);
  }

  // Nested parameter struct under a sub-map.
  template <class P>
  void section(const char* key, P& sub) {
    seen_.insert(key);
    const YAML::Node n = lookup(key);
    if (!n) return;
    if (!n.IsMap()) {
      add_error(key, "expected a map of parameters");
      return;
    }
    ParamReader child(n, source_, path(key));
    sub.visit(child);
    child.finish();
    for (auto& e : child.errors_) errors_.push_back(std::move(e));
  }

  // Reports the keys of the map that no field() claimed.
  void finish() {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      // A key that is a list or a map ("[a, b]: 1") has no name: say so rather than throw (found by
      // fuzz/scenario_yaml_fuzz.cpp).
      if (!kv.first.IsScalar()) {
        errors_.push_back(source_ + ": a key " + (prefix_.empty() ? std::string("at the top level") : "under '" + prefix_ + "'") +
                          " is a list or a map, not a parameter name");
        continue;
      }
      const std::string k = kv.first.as<std::string>();
      if (!seen_.count(k)) {
        std::string known;
        for (const auto& s : seen_) known += (known.empty() ? "" : ", ") + s;
        errors_.push_back(source_ + ": unknown key '" + path(k.c_str()) + "' (known keys: " + known + ")");
      }
    }
  }

  [[nodiscard]] const std::vector<std::string>& errors() const { return errors_; }

 private:
  YAML::Node lookup(const char* key) const {
    if (!node_ || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    YAML::Node n = node_[key];
    if (!n || n.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
    return n;
  }
  std::string path(const char* key) const { return prefix_.empty() ? std::string(key) : prefix_ + "." + key; }
  static std::string scalar_text(const YAML::Node& n) { return n.IsScalar() ? n.Scalar() : std::string("<not a scalar>"); }
  void add_error(const char* key, const std::string& what) { errors_.push_back(source_ + ": key '" + path(key) + "': " + what); }

  YAML::Node node_;
  std::string source_;
  std::string prefix_;
  std::set<std::string> seen_;
  std::vector<std::string> errors_;
};

// Writes the effective values of a parameter struct as YAML (the same keys load_params reads).
class ParamWriter {
 public:
  template <class T>
  void field(const char* key, const T& value, T, T) { out_[key] = value; }
  void field(const char* key, const bool& value) { out_[key] = value; }
  void field(const char* key, const std::string& value) { out_[key] = value; }
  template <class E>
  void choice(const char* key, const E& value, const std::vector<std::pair<std::string, E>>& options) {
    for (const auto& [name, e] : options)
      if (e == value) out_[key] = name;
  }
  template <class T>
  void field(const char* key, const std::vector<T>& value, T, T) { out_[key] = value; }
  template <class P>
  void section(const char* key, P& sub) {
    ParamWriter child;
    sub.visit(child);
    out_[key] = child.out_;
  }
  [[nodiscard]] YAML::Node node() const { return out_; }

 private:
  YAML::Node out_{YAML::NodeType::Map};
};

// Loads a parameter struct from a YAML map, starting from its defaults. An empty or null node
// gives the defaults. `source` names where the node came from in error messages.
template <class P>
Result<P> load_params(const YAML::Node& node, const std::string& source) {
  P p{};
  if (node && !node.IsNull() && !node.IsMap()) {
    return make_error(ErrorCode::kParseError, source + ": expected a map of parameters");
  }
  ParamReader reader(node, source);
  p.visit(reader);
  reader.finish();
  if (!reader.errors().empty()) {
    std::string msg;
    for (const auto& e : reader.errors()) msg += (msg.empty() ? "" : "\n") + e;
    return make_error(ErrorCode::kInvalidArgument, msg);
  }
  return p;
}

// Parses a YAML file; errors name the file and the line of a syntax error.
Result<YAML::Node> load_yaml_file(const std::string& path);

// Loads a parameter struct from a YAML file, optionally from a sub-map ("tracker.kcf").
template <class P>
Result<P> load_params_file(const std::string& path, const std::string& key_path = "") {
  auto root = load_yaml_file(path);
  if (!root) return root.error();
  YAML::Node node = YAML::Clone(*root);
  std::string where = path;
  if (!key_path.empty()) {
    std::string rest = key_path;
    while (!rest.empty()) {
      const auto dot = rest.find('.');
      const std::string part = rest.substr(0, dot);
      rest = dot == std::string::npos ? std::string() : rest.substr(dot + 1);
      if (!node.IsMap() || !node[part]) return P{};  // absent section: defaults
      node = node[part];
    }
    where += " (" + key_path + ")";
  }
  return load_params<P>(node, where);
}

template <class P>
YAML::Node dump_params(P p) {
  ParamWriter w;
  p.visit(w);
  return w.node();
}

}  // namespace skytrack
