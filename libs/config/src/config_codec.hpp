#pragma once
// How each field type of the parameter table is read from YAML, written back and printed,
// and the one-line ConfigError every refusal throws (config_table.hpp uses them).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/config/validated_config.hpp"

namespace canefollow::config_detail {

/// Throws the one-line ConfigError (a newline or tab from the file is shown escaped).
[[noreturn]] inline void fail(const std::string& message) {
  std::string line = "config: ";
  for (char ch : message) {
    if (ch == '\n') {
      line += "\\n";
    } else if (ch == '\t') {
      line += "\\t";
    } else {
      line += ch;
    }
  }
  throw ConfigError(line);
}

/// Shortest text that reads back to the same double (std::to_chars); YAML spellings for
/// infinities and NaN.
inline std::string num_text(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  std::array<char, 64> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), result.ptr);
}

/// num_text() marked as a float in YAML ("6.0", not "6").
inline std::string float_text(double v) {
  std::string s = num_text(v);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

inline std::string node_kind(const YAML::Node& n) {
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  if (n.IsNull()) return "nothing";
  return "'" + n.Scalar() + "'";
}

/// The scalar text of a node, or an error saying what was expected instead.
inline std::string scalar_of(const YAML::Node& n, const std::string& path,
                             const std::string& expected) {
  if (!n.IsDefined() || n.IsNull()) fail(path + " has no value (expected " + expected + ")");
  if (!n.IsScalar()) fail(path + " must be " + expected + ", got " + node_kind(n));
  return n.Scalar();
}

using Why = std::optional<std::string>;  // why a value is not allowed; empty when it is

// ---------------------------------------------------------------------------------------------
// Codecs: how each field type is read, written and printed.

template <class T>
struct Codec;

template <>
struct Codec<double> {
  static std::string type() { return "float"; }
  static double decode(const YAML::Node& n, const std::string& path) {
    const std::string s = scalar_of(n, path, "a number");
    try {
      return n.as<double>();
    } catch (const YAML::Exception&) {
      fail(path + " = '" + s + "' is not a number");
    }
  }
  static void encode(YAML::Emitter& out, double v) { out << float_text(v); }
  static std::string text(double v) { return num_text(v); }
  static bool finite(double v) { return std::isfinite(v); }
};

template <>
struct Codec<int> {
  static std::string type() { return "int"; }
  static int decode(const YAML::Node& n, const std::string& path) {
    const std::string s = scalar_of(n, path, "an integer");
    try {
      return n.as<int>();
    } catch (const YAML::Exception&) {
      fail(path + " = '" + s + "' is not an integer");
    }
  }
  static void encode(YAML::Emitter& out, int v) { out << std::to_string(v); }
  static std::string text(int v) { return std::to_string(v); }
  static bool finite(int) { return true; }
};

template <>
struct Codec<bool> {
  static std::string type() { return "bool"; }
  static bool decode(const YAML::Node& n, const std::string& path) {
    const std::string s = scalar_of(n, path, "true or false");
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(path + " = '" + s + "' is not allowed (allowed: true, false)");
    }
  }
  static void encode(YAML::Emitter& out, bool v) { out << (v ? "true" : "false"); }
  static std::string text(bool v) { return v ? "true" : "false"; }
  static bool finite(bool) { return true; }
};

template <>
struct Codec<std::string> {
  static std::string type() { return "string"; }
  static std::string decode(const YAML::Node& n, const std::string& path) {
    return scalar_of(n, path, "a string");
  }
  static void encode(YAML::Emitter& out, const std::string& v) { out << v; }
  static std::string text(const std::string& v) { return "'" + v + "'"; }
  static bool finite(const std::string&) { return true; }
};

// Enums are written as their names.
template <class E>
struct EnumNames;
template <>
struct EnumNames<Method> {
  static constexpr std::array<std::pair<const char*, Method>, 2> kNames{
      {{"paper", Method::kPaper}, {"improved", Method::kImproved}}};
};
template <>
struct EnumNames<Side> {
  static constexpr std::array<std::pair<const char*, Side>, 2> kNames{
      {{"right", Side::kRight}, {"left", Side::kLeft}}};
};
template <>
struct EnumNames<Switch> {
  static constexpr std::array<std::pair<const char*, Switch>, 3> kNames{
      {{"auto", Switch::kAuto}, {"on", Switch::kOn}, {"off", Switch::kOff}}};
};

template <class E>
requires std::is_enum_v<E>
struct Codec<E> {
  static std::string allowed() {
    std::string s;
    for (const auto& [name, value] : EnumNames<E>::kNames)
      s += (s.empty() ? "" : ", ") + std::string(name);
    return s;
  }
  static std::string type() { return "one of: " + allowed(); }
  static E decode(const YAML::Node& n, const std::string& path) {
    const std::string s = scalar_of(n, path, "one of: " + allowed());
    for (const auto& [name, value] : EnumNames<E>::kNames) {
      if (s == name) return value;
    }
    fail(path + " = '" + s + "' is not allowed (allowed: " + allowed() + ")");
  }
  static std::string text(E v) {
    for (const auto& [name, value] : EnumNames<E>::kNames) {
      if (v == value) return name;
    }
    return "?";
  }
  static void encode(YAML::Emitter& out, E v) { out << text(v); }
  static bool finite(E) { return true; }
};

/// A YAML list of exactly N numbers, `labels` naming the elements for the error message.
template <std::size_t N>
std::array<double, N> decode_numbers(const YAML::Node& n, const std::string& path,
                                     const char* labels) {
  const std::string expected = "a list of " + std::to_string(N) + " numbers " + labels;
  if (!n.IsDefined() || n.IsNull()) fail(path + " has no value (expected " + expected + ")");
  if (!n.IsSequence()) fail(path + " must be " + expected + ", got " + node_kind(n));
  if (n.size() != N) {
    fail(path + " has " + std::to_string(n.size()) + " elements, expected " + std::to_string(N) +
         " " + labels);
  }
  std::array<double, N> v{};
  for (std::size_t i = 0; i < N; ++i) {
    v[i] = Codec<double>::decode(n[i], path + "[" + std::to_string(i) + "]");
  }
  return v;
}

template <class Range>
void encode_numbers(YAML::Emitter& out, const Range& values) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double v : values) out << float_text(v);
  out << YAML::EndSeq;
}

template <class Range>
std::string numbers_text(const Range& values) {
  std::string s = "[";
  for (double v : values) s += (s.size() > 1 ? ", " : "") + num_text(v);
  return s + "]";
}

template <class Range>
bool all_finite(const Range& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

template <>
struct Codec<Vec3> {
  static std::string type() { return "[float, float, float]"; }
  static Vec3 decode(const YAML::Node& n, const std::string& path) {
    const auto v = decode_numbers<3>(n, path, "[x, y, z]");
    return Vec3(v[0], v[1], v[2]);
  }
  static std::array<double, 3> values(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
  static void encode(YAML::Emitter& out, const Vec3& v) { encode_numbers(out, values(v)); }
  static std::string text(const Vec3& v) { return numbers_text(values(v)); }
  static bool finite(const Vec3& v) { return all_finite(values(v)); }
};

template <>
struct Codec<std::array<double, 5>> {
  static std::string type() { return "[k1, k2, p1, p2, k3] float"; }
  static std::array<double, 5> decode(const YAML::Node& n, const std::string& path) {
    return decode_numbers<5>(n, path, "[k1, k2, p1, p2, k3]");
  }
  static void encode(YAML::Emitter& out, const std::array<double, 5>& v) { encode_numbers(out, v); }
  static std::string text(const std::array<double, 5>& v) { return numbers_text(v); }
  static bool finite(const std::array<double, 5>& v) { return all_finite(v); }
};

template <>
struct Codec<RangeConfig> {
  static std::string type() { return "[min, max] float"; }
  static RangeConfig decode(const YAML::Node& n, const std::string& path) {
    const auto v = decode_numbers<2>(n, path, "[min, max]");
    return {v[0], v[1]};
  }
  static std::array<double, 2> values(const RangeConfig& r) { return {r.min, r.max}; }
  static void encode(YAML::Emitter& out, const RangeConfig& r) { encode_numbers(out, values(r)); }
  static std::string text(const RangeConfig& r) { return numbers_text(values(r)); }
  static bool finite(const RangeConfig& r) { return all_finite(values(r)); }
};

template <>
struct Codec<std::vector<int>> {
  static std::string type() { return "[int, ...]"; }
  static std::vector<int> decode(const YAML::Node& n, const std::string& path) {
    if (!n.IsDefined() || n.IsNull()) fail(path + " has no value (expected a list of integers)");
    if (!n.IsSequence()) fail(path + " must be a list of integers, got " + node_kind(n));
    std::vector<int> v;
    for (std::size_t i = 0; i < n.size(); ++i) {
      v.push_back(Codec<int>::decode(n[i], path + "[" + std::to_string(i) + "]"));
    }
    return v;
  }
  static void encode(YAML::Emitter& out, const std::vector<int>& v) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int i : v) out << std::to_string(i);
    out << YAML::EndSeq;
  }
  static std::string text(const std::vector<int>& v) {
    std::string s = "[";
    for (int i : v) s += (s.size() > 1 ? ", " : "") + std::to_string(i);
    return s + "]";
  }
  static bool finite(const std::vector<int>&) { return true; }
};

}  // namespace canefollow::config_detail
