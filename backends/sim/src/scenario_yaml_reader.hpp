#pragma once
// Reading a scenario file's YAML (scenario_parse.cpp): a map node with its dotted key path,
// whose accessors check every key and value and throw ScenarioError naming the file, the key,
// the value and what is allowed.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <sstream>
#include <string>

#include "canefollow/sim/scenario.hpp"

namespace canefollow::sim::scenario_yaml {

inline std::string fmt_double(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// A map node with its dotted key path, for error messages that name key, value and range.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path, const std::string& source)
      : node_(node), path_(std::move(path)), source_(source) {
    // A missing key reads as an invalid node, whose type yaml-cpp throws for: name it here.
    if (!node_.IsDefined()) fail(path_.empty() ? "(top level)" : path_, "missing (a map)");
    if (!node_.IsMap()) fail(path_.empty() ? "(top level)" : path_, "must be a map");
  }

  // Every key of the map must be one of `allowed`.
  void only(std::initializer_list<const char*> allowed) const {
    for (const auto& kv : node_) {
      // A list or a map as a key (`{[a]: 1}`) has no name: refused here, not by yaml-cpp.
      if (!kv.first.IsScalar()) {
        fail(path_.empty() ? "(top level)" : path_, "has a key that is not a name");
      }
      const std::string key = kv.first.Scalar();
      const bool known =
          std::any_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; });
      if (!known) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        fail(key_path(key), "unknown key (allowed here: " + list + ")");
      }
    }
  }

  bool has(const char* key) const { return static_cast<bool>(node_[key]); }
  YAML::Node node(const char* key) const { return node_[key]; }
  std::string key_path(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }

  double number(const char* key, double lo, double hi, double fallback, bool required = false,
                bool lo_open = false) const {
    if (!has(key)) {
      if (required) fail(key_path(key), "missing (a number in " + range(lo, hi, lo_open) + ")");
      return fallback;
    }
    const YAML::Node n = node_[key];
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key_path(key),
           "= '" + scalar_text(n) + "' is not a number (allowed " + range(lo, hi, lo_open) + ")");
    }
    if (!std::isfinite(v) || v < lo || v > hi || (lo_open && v == lo)) {
      fail(key_path(key),
           "= " + fmt_double(v) + " is out of range (allowed " + range(lo, hi, lo_open) + ")");
    }
    return v;
  }

  int integer(const char* key, int lo, int hi, int fallback, bool required = false) const {
    if (!has(key)) {
      if (required) fail(key_path(key), "missing");
      return fallback;
    }
    const YAML::Node n = node_[key];
    int v = 0;
    try {
      v = n.as<int>();
    } catch (const YAML::Exception&) {
      fail(key_path(key), "= '" + scalar_text(n) + "' is not an integer (allowed " +
                              std::to_string(lo) + " .. " + std::to_string(hi) + ")");
    }
    if (v < lo || v > hi) {
      fail(key_path(key), "= " + std::to_string(v) + " is out of range (allowed " +
                              std::to_string(lo) + " .. " + std::to_string(hi) + ")");
    }
    return v;
  }

  std::string text(const char* key, const std::string& fallback, bool required = false) const {
    if (!has(key)) {
      if (required) fail(key_path(key), "missing");
      return fallback;
    }
    const YAML::Node n = node_[key];
    if (!n.IsScalar()) fail(key_path(key), "must be a string");
    return n.as<std::string>();
  }

  std::string choice(const char* key, std::initializer_list<const char*> allowed,
                     const std::string& fallback, bool required = false) const {
    const std::string v = text(key, fallback, required);
    for (const char* a : allowed) {
      if (v == a) return v;
    }
    std::string list;
    for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
    fail(key_path(key), "= '" + v + "' (allowed: " + list + ")");
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vector(const char* key, double lo, double hi) const {
    Eigen::Matrix<double, N, 1> out = Eigen::Matrix<double, N, 1>::Zero();
    if (!has(key)) return out;
    const YAML::Node n = node_[key];
    if (!n.IsSequence() || n.size() != static_cast<std::size_t>(N)) {
      fail(key_path(key), "must be a list of " + std::to_string(N) + " numbers");
    }
    for (int i = 0; i < N; ++i) {
      double v = 0.0;
      try {
        v = n[static_cast<std::size_t>(i)].as<double>();
      } catch (const YAML::Exception&) {
        fail(key_path(key) + "[" + std::to_string(i) + "]", "is not a number");
      }
      if (!std::isfinite(v) || v < lo || v > hi) {
        fail(key_path(key) + "[" + std::to_string(i) + "]",
             "= " + fmt_double(v) + " is out of range (allowed " + range(lo, hi, false) + ")");
      }
      out(i) = v;
    }
    return out;
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ScenarioError("scenario " + source_ + ": " + key + " " + what);
  }
  const std::string& source() const { return source_; }

 private:
  static std::string range(double lo, double hi, bool lo_open) {
    return std::string(lo_open ? "(" : "[") + fmt_double(lo) + ", " + fmt_double(hi) + "]";
  }
  static std::string scalar_text(const YAML::Node& n) {
    return n.IsScalar() ? n.Scalar() : std::string("(not a scalar)");
  }

  YAML::Node node_;
  std::string path_;
  const std::string& source_;
};

inline YAML::Node sequence(const MapReader& r, const char* key) {
  const YAML::Node n = r.node(key);
  if (!n.IsDefined()) r.fail(r.key_path(key), "missing (a list)");
  if (!n.IsSequence()) r.fail(r.key_path(key), "must be a list");
  return n;
}

}  // namespace canefollow::sim::scenario_yaml
