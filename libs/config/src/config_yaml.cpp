// The robot configuration file: one table of parameters drives loading, emitting,
// validation and the key reference (in the style of ros2's generate_parameter_library).
//
// To add a field: add it to config.hpp, then add ONE line to root_table() (or
// camera_table() / pid_params()) below: key path, member, allowed range, description.
#include "canefollow/config/config_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <type_traits>
#include <utility>

namespace canefollow {

namespace {

// ---------------------------------------------------------------------------------------------
// Errors and number text

/// Throws the one-line ConfigError (a newline or tab from the file is shown escaped).
[[noreturn]] void fail(const std::string& message) {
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
std::string num_text(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  std::array<char, 64> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), result.ptr);
}

/// num_text() marked as a float in YAML ("6.0", not "6").
std::string float_text(double v) {
  std::string s = num_text(v);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

std::string node_kind(const YAML::Node& n) {
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  if (n.IsNull()) return "nothing";
  return "'" + n.Scalar() + "'";
}

/// The scalar text of a node, or an error saying what was expected instead.
std::string scalar_of(const YAML::Node& n, const std::string& path, const std::string& expected) {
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

// ---------------------------------------------------------------------------------------------
// Rules (allowed ranges) and parameters

/// What a parameter allows: `text` for the docs, `fails(owner, value)` says why a value is
/// not allowed (or nothing). The owner is given for rules between keys.
template <class F>
struct Rule {
  std::string text;
  F fails;
};
template <class F>
Rule(const char*, F) -> Rule<F>;
template <class F>
Rule(std::string, F) -> Rule<F>;

auto any_value() {
  return Rule{"any", [](const auto&, const auto&) -> Why { return std::nullopt; }};
}
auto positive() {
  return Rule{"> 0", [](const auto&, const auto& v) -> Why {
                if (v > 0) return std::nullopt;
                return "must be > 0";
              }};
}
auto non_negative() {
  return Rule{">= 0", [](const auto&, const auto& v) -> Why {
                if (v >= 0) return std::nullopt;
                return "must be >= 0";
              }};
}
auto at_least(double lo) {
  return Rule{">= " + num_text(lo), [lo](const auto&, const auto& v) -> Why {
                if (v >= lo) return std::nullopt;
                return "must be >= " + num_text(lo);
              }};
}
auto in_range(double lo, double hi) {
  const std::string text = "[" + num_text(lo) + ", " + num_text(hi) + "]";
  return Rule{text, [lo, hi, text](const auto&, const auto& v) -> Why {
                if (v >= lo && v <= hi) return std::nullopt;
                return "must be in " + text;
              }};
}
auto above_up_to(double lo, double hi) {
  const std::string text = "(" + num_text(lo) + ", " + num_text(hi) + "]";
  return Rule{text, [lo, hi, text](const auto&, const auto& v) -> Why {
                if (v > lo && v <= hi) return std::nullopt;
                return "must be in " + text;
              }};
}
auto non_empty() {
  return Rule{"not empty", [](const auto&, const std::string& v) -> Why {
                if (!v.empty()) return std::nullopt;
                return "must not be empty";
              }};
}
auto min_not_above_max() {
  return Rule{"min <= max", [](const auto&, const RangeConfig& r) -> Why {
                if (r.min <= r.max) return std::nullopt;
                return "must have min <= max";
              }};
}
/// A frequency of a discrete filter run at rate_hz: positive and below the Nyquist frequency.
auto below_nyquist() {
  return Rule{"(0, rate_hz / 2)", [](const Config& c, double v) -> Why {
                if (v <= 0) return "must be > 0";
                if (v >= c.rate_hz / 2) {
                  return "must be below rate_hz / 2 = " + num_text(c.rate_hz / 2) + " Hz";
                }
                return std::nullopt;
              }};
}
/// A principal point coordinate: inside the image, [0, size).
template <class Size>
auto inside_image(Size size, const char* size_name) {
  return Rule{"[0, " + std::string(size_name) + ")",
              [size, size_name](const CameraConfig& c, double v) -> Why {
                const int extent = size(c);
                if (v >= 0 && v < extent) return std::nullopt;
                return "must be inside the image, in [0, " + std::string(size_name) + " = " +
                       std::to_string(extent) + ")";
              }};
}

/// The AprilTag 3 families (apriltag/tag*.h of libapriltag 3.3).
constexpr std::array<const char*, 8> kTagFamilies{
    "tag36h11",       "tag25h9",          "tag16h5",          "tagCircle21h7",
    "tagCircle49h12", "tagStandard41h12", "tagStandard52h13", "tagCustom48h12"};

auto tag_family() {
  std::string allowed;
  for (const char* f : kTagFamilies) allowed += (allowed.empty() ? "" : ", ") + std::string(f);
  return Rule{"one of: " + allowed, [allowed](const auto&, const std::string& v) -> Why {
                for (const char* f : kTagFamilies) {
                  if (v == f) return std::nullopt;
                }
                return "is not an AprilTag family (allowed: " + allowed + ")";
              }};
}

/// The ids of one leg's two tags (t0, t1 or t2, t3): exactly 2, distinct, >= 0, and none
/// shared with `other` (the other leg's ids; null for the first leg).
template <class Other>
auto leg_ids(Other other, const char* other_key) {
  return Rule{std::string("2 distinct ids >= 0, none in ") + other_key,
              [other, other_key](const Config& c, const std::vector<int>& ids) -> Why {
                if (ids.size() != 2) {
                  return "must have exactly 2 ids (the leg's two tags), got " +
                         std::to_string(ids.size());
                }
                if (ids[0] < 0 || ids[1] < 0) return "must be ids >= 0";
                if (ids[0] == ids[1]) return "lists id " + std::to_string(ids[0]) + " twice";
                const std::vector<int>& others = other(c);
                for (int id : ids) {
                  if (std::find(others.begin(), others.end(), id) != others.end()) {
                    return "shares id " + std::to_string(id) + " with " + other_key + " = " +
                           Codec<std::vector<int>>::text(others) + "; a tag is on one leg only";
                  }
                }
                return std::nullopt;
              }};
}

auto release_below_limit() {
  return Rule{"[0, safety.handle_force_limit_n)", [](const Config& c, double v) -> Why {
                if (v < 0) return "must be >= 0";
                if (v >= c.safety.handle_force_limit_n) {
                  return "must be below safety.handle_force_limit_n = " +
                         num_text(c.safety.handle_force_limit_n) + " N";
                }
                return std::nullopt;
              }};
}

/// One parameter of a table: key path (dotted, relative to Owner), and how to read, write,
/// print and check it.
template <class Owner>
struct Param {
  std::string key;
  std::string type;
  std::string range;
  std::string description;
  bool block = false;  // emitted as a block (list of maps): the comment goes after the key
  std::function<void(Owner&, const YAML::Node&, const std::string& path)> load;
  std::function<void(YAML::Emitter&, const Owner&)> emit;
  std::function<std::string(const Owner&)> text;
  std::function<void(const Owner&, const std::string& path)> check;
};

template <class Owner>
using Table = std::vector<Param<Owner>>;

/// A parameter of a field type with a Codec. `get` is a generic accessor
/// `[](auto& o) -> auto& { return o.member; }`, used on both const and mutable owners.
template <class Owner, class Get, class F>
Param<Owner> make_param(std::string key, Get get, Rule<F> rule, std::string description) {
  using T = std::remove_cvref_t<decltype(get(std::declval<Owner&>()))>;
  Param<Owner> p;
  p.key = std::move(key);
  p.type = Codec<T>::type();
  p.range = rule.text;
  if constexpr (std::is_enum_v<T>) {
    if (p.range == "any") p.range = Codec<T>::allowed();
  } else if constexpr (std::is_same_v<T, bool>) {
    if (p.range == "any") p.range = "true, false";
  }
  p.description = std::move(description);
  p.load = [get](Owner& o, const YAML::Node& n, const std::string& path) {
    get(o) = Codec<T>::decode(n, path);
  };
  p.emit = [get](YAML::Emitter& out, const Owner& o) { Codec<T>::encode(out, get(o)); };
  p.text = [get](const Owner& o) { return Codec<T>::text(get(o)); };
  p.check = [get, fails = rule.fails](const Owner& o, const std::string& path) {
    const T& v = get(o);
    if (!Codec<T>::finite(v)) fail(path + " = " + Codec<T>::text(v) + " must be finite");
    if (Why why = fails(o, v)) fail(path + " = " + Codec<T>::text(v) + " " + *why);
  };
  return p;
}

#define CF_KEY(key_path, member, rule, description) \
  make_param<Owner>(                                \
      key_path, [](auto& o) -> auto& { return o.member; }, rule, description)
#define CF_PARAM(member, rule, description) CF_KEY(#member, member, rule, description)

// ---------------------------------------------------------------------------------------------
// Loading and emitting a map of a table

std::vector<std::string> split_key(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  return parts;
}

/// The names directly under `section` ("" for the top) in table order.
template <class Owner>
std::vector<std::string> children_of(const Table<Owner>& table, const std::string& section) {
  std::vector<std::string> names;
  const std::string prefix = section.empty() ? "" : section + ".";
  for (const auto& p : table) {
    if (p.key.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = p.key.substr(prefix.size());
    const std::string name = rest.substr(0, rest.find('.'));
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  return names;
}

/// Loads the map `node`, which sits at `section` of the table, into `out`. `prefix` is put
/// before every key in messages (e.g. `cameras[1].`); `seen` collects the keys loaded.
template <class Owner>
void load_map(const Table<Owner>& table, const YAML::Node& node, Owner& out,
              const std::string& prefix, const std::string& section, std::set<std::string>& seen) {
  const std::string here = prefix + section;
  const auto known = children_of(table, section);
  auto known_list = [&known] {
    std::string s;
    for (const auto& k : known) s += (s.empty() ? "" : ", ") + k;
    return s;
  };
  if (node.IsNull()) return;  // `section:` with nothing under it: no overrides
  if (!node.IsMap()) {
    fail((here.empty() ? std::string("the top level") : here) +
         " must be a map (keys: " + known_list() + "), got " + node_kind(node));
  }
  std::set<std::string> in_this_map;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) fail("a key under '" + here + "' is not a plain name");
    const std::string name = kv.first.Scalar();
    const std::string rel = section.empty() ? name : section + "." + name;
    if (!in_this_map.insert(name).second) fail("duplicate key '" + prefix + rel + "'");
    const auto it = std::find_if(table.begin(), table.end(),
                                 [&rel](const Param<Owner>& p) { return p.key == rel; });
    if (it != table.end()) {
      it->load(out, kv.second, prefix + rel);
      seen.insert(rel);
    } else if (std::find(known.begin(), known.end(), name) != known.end()) {
      load_map(table, kv.second, out, prefix, rel, seen);
    } else {
      fail("unknown key '" + prefix + rel + "' (known: " + known_list() + ")");
    }
  }
}

/// Emits the keys of `table` from `o` into the open map of `out`, opening nested maps for
/// dotted keys. `notes` gives a comment for a section.
template <class Owner>
void emit_map(const Table<Owner>& table, YAML::Emitter& out, const Owner& o,
              const std::map<std::string, std::string>& notes, bool comments) {
  std::vector<std::string> open;
  auto path_of = [&open] {
    std::string s;
    for (const auto& part : open) s += (s.empty() ? "" : ".") + part;
    return s;
  };
  for (const auto& p : table) {
    auto parts = split_key(p.key);
    const std::string leaf = parts.back();
    parts.pop_back();
    std::size_t common = 0;
    while (common < open.size() && common < parts.size() && open[common] == parts[common]) {
      ++common;
    }
    while (open.size() > common) {
      out << YAML::EndMap;
      open.pop_back();
    }
    while (open.size() < parts.size()) {
      open.push_back(parts[open.size()]);
      out << YAML::Key << open.back();
      const auto note = notes.find(path_of());
      if (comments && note != notes.end()) out << YAML::Comment(note->second);
      out << YAML::Value << YAML::BeginMap;
    }
    const std::string comment =
        p.description + (p.range == "any" ? std::string() : " (allowed: " + p.range + ")");
    out << YAML::Key << leaf;
    if (comments && p.block) out << YAML::Comment(comment);
    out << YAML::Value;
    p.emit(out, o);
    if (comments && !p.block) out << YAML::Comment(comment);
  }
  while (!open.empty()) {
    out << YAML::EndMap;
    open.pop_back();
  }
}

template <class Owner>
void check_all(const Table<Owner>& table, const Owner& o, const std::string& prefix) {
  for (const auto& p : table) p.check(o, prefix + p.key);
}

// ---------------------------------------------------------------------------------------------
// The tables

const Table<CameraConfig>& camera_table() {
  using Owner = CameraConfig;
  static const Table<CameraConfig> table{
      CF_PARAM(name, non_empty(), "unique name of the camera, used in logs"),
      CF_PARAM(width, positive(), "image width, px"),
      CF_PARAM(height, positive(), "image height, px"),
      CF_PARAM(fx, positive(), "focal length along x, px"),
      CF_PARAM(fy, positive(), "focal length along y, px"),
      CF_PARAM(cx, inside_image([](const CameraConfig& c) { return c.width; }, "width"),
               "principal point x, px"),
      CF_PARAM(cy, inside_image([](const CameraConfig& c) { return c.height; }, "height"),
               "principal point y, px"),
      CF_PARAM(distortion, any_value(), "OpenCV distortion coefficients"),
      CF_KEY("X_body_cam.xyz_m", xyz_m, any_value(),
             "position of the optical centre in the body frame, m"),
      CF_KEY("X_body_cam.rpy_deg", rpy_deg, any_value(),
             "orientation [roll, pitch, yaw] of the camera frame (OpenCV: x right, y down, z "
             "forward) in the body frame, R = Rz(yaw) Ry(pitch) Rx(roll), deg"),
  };
  return table;
}

/// The six gains and limits of one PID axis under `key` (control.pid_x, ...); `out_unit` is
/// the unit of its output (the body velocity command).
template <class Owner, class GetAxis>
void add_pid_params(Table<Owner>& table, const std::string& key, GetAxis axis,
                    const std::string& err_unit, const std::string& out_unit) {
  auto field = [axis](auto member) {
    return [ axis, member ](auto& o) -> auto& {
      return axis(o).*member;
    };
  };
  const std::string gain = out_unit + " per " + err_unit;
  table.push_back(make_param<Owner>(key + ".kp", field(&PidAxisConfig::kp), non_negative(),
                                    "proportional gain, " + gain));
  table.push_back(make_param<Owner>(key + ".ki", field(&PidAxisConfig::ki), non_negative(),
                                    "integral gain, " + gain + " s"));
  table.push_back(make_param<Owner>(key + ".kd", field(&PidAxisConfig::kd), non_negative(),
                                    "derivative gain, " + out_unit + " per " + err_unit + "/s"));
  table.push_back(make_param<Owner>(key + ".d_cutoff_hz", field(&PidAxisConfig::d_cutoff_hz),
                                    below_nyquist(),
                                    "cutoff of the first-order filter on the derivative, Hz"));
  table.push_back(make_param<Owner>(key + ".i_limit", field(&PidAxisConfig::i_limit),
                                    non_negative(),
                                    "cap on |integral contribution| (anti-windup), " + out_unit));
  table.push_back(make_param<Owner>(key + ".out_limit", field(&PidAxisConfig::out_limit),
                                    positive(), "cap on |output|, " + out_unit));
}

/// The list of cameras: a list of maps, each loaded with camera_table(); every camera in a
/// file must give every camera key.
Param<Config> cameras_param() {
  Param<Config> p;
  p.key = "cameras";
  p.type = "list of cameras";
  p.range = "at least one, names unique";
  p.description = "the cameras, each with the keys cameras[].* below";
  p.block = true;
  p.load = [](Config& cfg, const YAML::Node& n, const std::string& path) {
    if (!n.IsSequence()) fail(path + " must be a list of cameras, got " + node_kind(n));
    std::vector<CameraConfig> cameras;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string prefix = path + "[" + std::to_string(i) + "].";
      if (!n[i].IsMap()) {
        fail(path + "[" + std::to_string(i) + "] must be a map of camera keys, got " +
             node_kind(n[i]));
      }
      CameraConfig cam;
      std::set<std::string> seen;
      load_map(camera_table(), n[i], cam, prefix, "", seen);
      for (const auto& param : camera_table()) {
        if (seen.count(param.key) == 0) {
          fail(prefix + param.key + " is missing (a camera in the file gives every camera key)");
        }
      }
      cameras.push_back(cam);
    }
    cfg.cameras = cameras;
  };
  p.emit = [](YAML::Emitter& out, const Config& cfg) {
    out << YAML::BeginSeq;
    const std::map<std::string, std::string> notes{
        {"X_body_cam", "the mount: pose of the camera in the body frame"}};
    for (std::size_t i = 0; i < cfg.cameras.size(); ++i) {
      out << YAML::BeginMap;
      emit_map(camera_table(), out, cfg.cameras[i], notes, i == 0);  // comments once
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  };
  p.text = [](const Config& cfg) {
    std::string s = "[";
    for (const auto& cam : cfg.cameras) s += (s.size() > 1 ? ", " : "") + cam.name;
    return s + "]";
  };
  p.check = [](const Config& cfg, const std::string& path) {
    if (cfg.cameras.empty()) fail(path + " is empty: at least one camera is needed");
    for (std::size_t i = 0; i < cfg.cameras.size(); ++i) {
      const std::string prefix = path + "[" + std::to_string(i) + "].";
      check_all(camera_table(), cfg.cameras[i], prefix);
      for (std::size_t j = 0; j < i; ++j) {
        if (cfg.cameras[j].name == cfg.cameras[i].name) {
          fail(prefix + "name = '" + cfg.cameras[i].name + "' is already the name of " + path +
               "[" + std::to_string(j) + "]; names must be unique");
        }
      }
    }
  };
  return p;
}

Table<Config> make_root_table() {
  using Owner = Config;
  Table<Config> t{
      CF_PARAM(method, any_value(),
               "the whole pipeline's method: paper (as published) or improved (the "
               "project's); the finer `auto` switches follow it"),
      CF_PARAM(rate_hz, positive(), "control and camera rate (paper: 120), Hz"),
      CF_PARAM(align_ticks_to_frames, any_value(),
               "shift the loop's tick phase (by 0.3 periods, at most once a second) while a "
               "free-running camera's frames arrive on the tick, none on one tick and two on "
               "the next"),
      CF_PARAM(side, any_value(),
               "which side of the user the robot walks on; left mirrors y of the target and "
               "of the detection region"),
      cameras_param(),
      CF_PARAM(tags.family, tag_family(), "AprilTag family"),
      CF_PARAM(tags.size_m, positive(),
               "edge of the tag's black square (the AprilTag library's tagsize), m"),
      CF_PARAM(tags.left_ids,
               leg_ids(
                   [](const Config& c) -> auto& { return c.tags.right_ids; }, "tags.right_ids"),
               "ids of t0, t1 on the left calf (eqs. 3-4)"),
      CF_PARAM(tags.right_ids,
               leg_ids(
                   [](const Config& c) -> auto& { return c.tags.left_ids; }, "tags.left_ids"),
               "ids of t2, t3 on the right calf (eqs. 3-4)"),
      CF_PARAM(detector.decimate, at_least(1.0),
               "apriltag quad_decimate: quads are found in an image decimated by this factor"),
      CF_PARAM(detector.blur_sigma, any_value(),
               "apriltag quad_sigma: Gaussian blur of the segmentation image (negative "
               "sharpens), px"),
      CF_PARAM(detector.threads, in_range(1, 64), "apriltag nthreads"),
      CF_PARAM(detector.refine_edges, any_value(),
               "apriltag refine_edges: snap the quad edges to strong gradients"),
      CF_PARAM(detector.sharpening, non_negative(), "apriltag decode_sharpening"),
      CF_PARAM(detector.max_hamming, in_range(0, 3),
               "detections with more corrected bits are dropped, bits"),
      CF_PARAM(detector.min_decision_margin, non_negative(),
               "detections with a lower decision margin are dropped"),
      CF_PARAM(attachment.l_t_m, positive(), "eqs. 3-4 l_t: attachment size, m"),
      CF_PARAM(attachment.d_t_m, positive(), "eqs. 3-4 d_t: attachment size, m"),
      CF_PARAM(person.calf_radius_m, positive(), "eqs. 3-4 l_l: calf radius at tag height, m"),
      CF_PARAM(person.ankle_below_tag_m, positive(),
               "fusion.track_ankles: distance along the calf axis from the tag attachment down "
               "to the ankle joint (tag height minus ankle height), m"),
      CF_PARAM(detection_region.x_m, min_not_above_max(),
               "eq. 2 region R1 along body x: tags outside are dropped, m"),
      CF_PARAM(detection_region.y_m, min_not_above_max(),
               "R1 along body y, for side right (mirrored for side left), m"),
      CF_PARAM(detection_region.z_m, min_not_above_max(), "R1 along body z, m"),
      CF_PARAM(fusion.delta1_ms, positive(),
               "eq. 10 delta1: a leg unseen this long means the user has stopped, ms"),
      CF_PARAM(fusion.delta2_ms, positive(),
               "eq. 10 delta2: the last two detections this close allow extrapolation, ms"),
      CF_PARAM(fusion.standing_width_m, positive(),
               "eq. 10 d: lateral distance of the legs of a standing user, m"),
      CF_PARAM(fusion.joint_solve, any_value(),
               "one pose solve per leg over all corners of all cameras (auto: improved)"),
      CF_PARAM(fusion.circular_mean, any_value(),
               "circular instead of arithmetic angle means, eqs. 8 and 11 (auto: improved)"),
      CF_PARAM(fusion.reject_flip, any_value(),
               "reject the wrong one of the two IPPE pose solutions (auto: improved)"),
      CF_PARAM(fusion.kalman, any_value(),
               "per-leg constant-velocity Kalman filter instead of the eq. 10 rule table "
               "(auto: improved)"),
      CF_PARAM(fusion.odom_tracker, any_value(),
               "track the person in the odom frame (wheel odometry) with a constant-velocity "
               "Kalman filter instead of low-passing P_hc in the body frame (auto: improved)"),
      CF_PARAM(fusion.heading_from_walking, any_value(),
               "the person's heading is their walking direction (from the tracker's velocity) "
               "rather than the calf yaw, which swings with gait (auto: improved)"),
      CF_PARAM(fusion.track_ankles, any_value(),
               "the person tracker follows the midpoint of the ankles (each calf axis followed "
               "down by person.ankle_below_tag_m) instead of the calves at tag height, which "
               "lead the body by the knee's flexion (auto: improved)"),
      CF_PARAM(fusion.legs_in_odom, any_value(),
               "run the per-leg Kalman filters in the odom frame (wheel odometry), where a "
               "planted foot stands still, instead of the body frame; only with "
               "fusion.kalman and fusion.odom_tracker (auto: improved)"),
      CF_PARAM(fusion.single_leg, any_value(),
               "bench Test 2 only: P_hc is the left leg's state (a single tag on a fixture) "
               "instead of the midpoint of the legs (eq. 11)"),
      CF_PARAM(fusion.tracker.accel_noise_mps2, positive(),
               "tracker: white-acceleration process noise, m/s^2"),
      CF_PARAM(fusion.tracker.meas_noise_m, positive(),
               "tracker: per-axis noise of one P_hc fix about the body's path, m"),
      CF_PARAM(fusion.tracker.gate_m, positive(),
               "tracker: fixes further than this from the prediction are rejected, m"),
      CF_PARAM(fusion.tracker.reinit_after_gated, at_least(1),
               "tracker: this many rejected fixes in a row restart the track"),
      CF_PARAM(fusion.tracker.heading_min_speed_mps, non_negative(),
               "tracker: below this speed the heading is the low-passed calf yaw, m/s"),
      CF_PARAM(fusion.tracker.heading_full_speed_mps, positive(),
               "tracker: from this speed on the heading is the walking direction, m/s"),
      CF_PARAM(fusion.tracker.stand_window_s, positive(),
               "tracker: the person stands when every fix of this window is near the newest, s"),
      CF_PARAM(fusion.tracker.stand_distance_m, positive(), "tracker: ... within this distance, m"),
      CF_PARAM(fusion.tracker.stand_tau_s, positive(),
               "tracker: when standing, the estimate settles on the fixes with this time "
               "constant, s"),
      CF_PARAM(fusion.tracker.maneuver_tau_s, positive(),
               "tracker: time constant of the innovations' running mean, s"),
      CF_PARAM(fusion.tracker.maneuver_bias_m, positive(),
               "tracker: a running mean beyond this is a manoeuvre (start, stop), m"),
      CF_PARAM(fusion.tracker.maneuver_gain, at_least(1.0),
               "tracker: process noise factor during a manoeuvre"),
      CF_PARAM(fusion.tracker.yaw_tau_s, positive(),
               "tracker: time constant of the calf-yaw low-pass, s"),
      CF_PARAM(fusion.max_leg_tilt_deg, above_up_to(0, 90),
               "reject_flip: a pose solution that tilts the calf more than this from upright "
               "is the wrong one, deg"),
      CF_PARAM(fusion.kf.accel_noise_mps2, positive(),
               "white-acceleration process noise of x and y, m/s^2"),
      CF_PARAM(fusion.kf.yaw_accel_noise_radps2, positive(),
               "white-acceleration process noise of theta, rad/s^2"),
      CF_PARAM(fusion.kf.meas_noise_m, positive(), "per-axis position noise of one leg fix, m"),
      CF_PARAM(fusion.kf.meas_noise_deg, positive(), "heading noise of one leg fix, deg"),
      CF_PARAM(fusion.kf.gate_chi2, positive(),
               "chi-square innovation gate (3 dof; 16.27 is p = 0.001)"),
      CF_PARAM(fusion.kf.max_predict_s, positive(),
               "beyond this without a fix a leg is held, not extrapolated, s"),
      CF_PARAM(fusion.kf.coast_tau_s, non_negative(),
               "without fixes the predicted velocity decays with this time constant (0: "
               "constant velocity); in the odom frame an unseen swinging foot is about to land "
               "and a planted one stays put, s"),
      CF_PARAM(fusion.kf.reinit_after_gated, at_least(1),
               "this many gated (rejected) fixes in a row restart the leg's track"),
      CF_PARAM(filter.order, in_range(1, 8), "order of the Butterworth low-pass on P_hc"),
      CF_PARAM(filter.cutoff_hz, below_nyquist(),
               "cutoff of the Butterworth low-pass on P_hc (the paper's 100 Hz at 120 Hz is "
               "above Nyquist), Hz"),
      CF_PARAM(control.target.x_m, any_value(),
               "following rule: the person's x in the body frame, m"),
      CF_PARAM(control.target.y_m, any_value(),
               "following rule: the person's y, for side right (mirrored for left), m"),
      CF_PARAM(control.target.theta_deg, in_range(-180, 180),
               "following rule: the person's heading, for side right (mirrored for left), deg"),
  };
  add_pid_params(
      t, "control.pid_x", [](auto& o) -> auto& { return o.control.pid_x; }, "m", "m/s");
  add_pid_params(
      t, "control.pid_y", [](auto& o) -> auto& { return o.control.pid_y; }, "m", "m/s");
  add_pid_params(
      t, "control.pid_theta", [](auto& o) -> auto& { return o.control.pid_theta; }, "rad", "rad/s");
  const Table<Config> rest{
      CF_PARAM(control.feedforward, any_value(),
               "feed the person's estimated velocity forward (auto: improved)"),
      CF_PARAM(control.latency_compensation, any_value(),
               "predict the person to when the command takes effect (auto: improved)"),
      CF_PARAM(control.turn_coupling, any_value(),
               "account for the shift that turning puts on the person (auto: improved)"),
      CF_PARAM(control.latency_s, non_negative(),
               "latency compensation: command to wheel response, s"),
      CF_PARAM(limits.max_speed_mps, positive(), "cap on |(vx, vy)|, m/s"),
      CF_PARAM(limits.max_wz_radps, positive(), "cap on |wz|, rad/s"),
      CF_PARAM(limits.max_accel_mps2, positive(), "cap on the linear acceleration, m/s^2"),
      CF_PARAM(limits.max_alpha_radps2, positive(), "cap on the angular acceleration, rad/s^2"),
      CF_PARAM(limits.max_jerk_mps3, positive(), "cap on the linear jerk, m/s^3"),
      CF_PARAM(limits.max_angular_jerk_radps3, positive(), "cap on the angular jerk, rad/s^3"),
      CF_PARAM(limits.stop_decel_mps2, positive(),
               "deceleration of the controlled stop (person lost or stopped), m/s^2"),
      CF_PARAM(base.wheel_radius_m, positive(), "eq. 12 r: Mecanum wheel radius, m"),
      CF_PARAM(base.a_plus_b_m, positive(), "eq. 12 a + b: half wheelbase plus half track, m"),
      CF_PARAM(base.max_wheel_radps, positive(), "cap on each wheel's speed, rad/s"),
      CF_PARAM(base.command_timeout_ms, in_range(1, 65535),
               "WHEEL_CMD timeout_ms: the MCU stops the wheels after this silence, ms"),
      CF_PARAM(base.serial.port, non_empty(), "serial device of the microcontroller link"),
      CF_PARAM(base.serial.baud, positive(), "serial baud rate, bit/s"),
      CF_PARAM(safety.lost_timeout_s, positive(), "no leg detected this long: controlled stop, s"),
      CF_PARAM(safety.reacquire_s, non_negative(),
               "both legs seen this long before following again, s"),
      CF_PARAM(safety.reacquire_max_gap_s, non_negative(),
               "longest detection gap that does not break the reacquire run, s"),
      CF_PARAM(safety.handle_force_limit_n, positive(),
               "handle load (magnitude of the 3-axis force) that brakes and holds the robot, N"),
      CF_PARAM(safety.handle_force_release_n, release_below_limit(),
               "the handle load must fall below this to release the hold, N"),
      CF_PARAM(safety.link_timeout_s, positive(), "STATUS silence that counts as a lost link, s"),
  };
  t.insert(t.end(), rest.begin(), rest.end());
  return t;
}

const Table<Config>& root_table() {
  static const Table<Config> table = make_root_table();
  return table;
}

const std::map<std::string, std::string>& root_notes() {
  static const std::map<std::string, std::string> notes{
      {"tags", "the AprilTags on the calves"},
      {"detector", "AprilTag 3 detector settings"},
      {"attachment", "the tag attachment on each calf (eqs. 3-4)"},
      {"person", "the user (eqs. 3-4)"},
      {"detection_region", "the box R1 in the body frame (eq. 2)"},
      {"fusion", "leg state fusion and occlusion compensation (eqs. 5-10)"},
      {"fusion.kf", "the per-leg Kalman filter (fusion.kalman)"},
      {"filter", "the Butterworth low-pass on P_hc (eq. 11 output)"},
      {"control", "the following controller"},
      {"control.target", "the following rule: the person's pose in the body frame"},
      {"control.pid_x", "vx from the x error"},
      {"control.pid_y", "vy from the y error"},
      {"control.pid_theta", "wz from the heading error"},
      {"limits", "motion limits, whatever the estimator says"},
      {"base", "the Mecanum base (eq. 12)"},
      {"base.serial", "the link to the microcontroller (protocol.md)"},
      {"safety", "the safety supervisor"},
  };
  return notes;
}

Config config_from_node(const YAML::Node& root) {
  Config cfg = default_config();
  if (!root.IsDefined() || root.IsNull()) {
    validate(cfg);
    return cfg;  // an empty file: the defaults
  }
  std::set<std::string> seen;
  load_map(root_table(), root, cfg, "", "", seen);
  validate(cfg);
  return cfg;
}

/// The one YAML document of a file (none: a null node, the defaults).
YAML::Node load_one_document(const std::string& text) {
  const std::vector<YAML::Node> docs = YAML::LoadAll(text);
  if (docs.size() > 1) {
    fail("the file holds " + std::to_string(docs.size()) +
         " YAML documents (separated by ---); a configuration is one");
  }
  return docs.empty() ? YAML::Node() : docs.front();
}

std::string parse_error(const YAML::ParserException& e) {
  return "line " + std::to_string(e.mark.line + 1) + ", column " +
         std::to_string(e.mark.column + 1) + ": not valid YAML: " + e.msg;
}

}  // namespace

Config config_from_yaml_string(const std::string& yaml) {
  YAML::Node root;
  try {
    root = load_one_document(yaml);
  } catch (const YAML::ParserException& e) {
    fail(parse_error(e));
  }
  try {
    return config_from_node(root);
  } catch (const YAML::Exception& e) {
    fail(std::string("cannot read the YAML: ") + e.what());
  }
}

Config load_config(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail("cannot read '" + path + "': no such file");
  if (std::filesystem::is_directory(path, ec)) {
    fail("cannot read '" + path + "': it is a directory");
  }
  std::ifstream in(path);
  if (!in) fail("cannot read '" + path + "': " + std::strerror(errno));
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) fail("cannot read '" + path + "': " + std::strerror(errno));
  YAML::Node root;
  try {
    root = load_one_document(text.str());
  } catch (const YAML::ParserException& e) {
    fail(path + ": " + parse_error(e));
  }
  try {
    return config_from_node(root);
  } catch (const YAML::Exception& e) {
    fail(path + ": cannot read the YAML: " + e.what());
  }
}

std::string config_to_yaml(const Config& cfg) {
  YAML::Emitter out;
  out << YAML::Comment("canefollow robot configuration (docs/configuration.md).") << YAML::Newline
      << YAML::Comment("A file may give any subset of these keys; the others keep their defaults.")
      << YAML::Newline
      << YAML::Comment(
             "A `cameras` list replaces the default cameras; each camera gives every key.")
      << YAML::Newline;
  out << YAML::BeginMap;
  emit_map(root_table(), out, cfg, root_notes(), true);
  out << YAML::EndMap;
  if (!out.good()) throw std::logic_error("config_to_yaml: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

void validate(const Config& cfg) {
  check_all(root_table(), cfg, "");
}

std::vector<ConfigKeyInfo> config_keys() {
  const Config defaults = default_config();
  std::vector<ConfigKeyInfo> keys;
  for (const auto& p : root_table()) {
    keys.push_back({p.key, p.type, p.text(defaults), p.range, p.description});
    if (p.key != "cameras") continue;
    for (const auto& c : camera_table()) {
      // One default when every default camera agrees, else each camera's.
      std::string value;
      bool same = true;
      for (const auto& cam : defaults.cameras)
        same = same && c.text(cam) == c.text(defaults.cameras[0]);
      if (same && !defaults.cameras.empty()) {
        value = c.text(defaults.cameras[0]);
      } else {
        for (const auto& cam : defaults.cameras) {
          value += (value.empty() ? "" : "; ") + cam.name + ": " + c.text(cam);
        }
      }
      keys.push_back({"cameras[]." + c.key, c.type, value, c.range, c.description});
    }
  }
  return keys;
}

std::string describe_config_keys() {
  auto cell = [](const std::string& s) {
    std::string out;
    for (char ch : s) {
      if (ch == '|') out += '\\';
      out += ch;
    }
    return out;
  };
  std::string s = "| key | type | default | allowed | description |\n|---|---|---|---|---|\n";
  for (const auto& k : config_keys()) {
    s += "| `" + k.key + "` | " + cell(k.type) + " | " + cell(k.default_value) + " | " +
         cell(k.range) + " | " + cell(k.description) + " |\n";
  }
  return s;
}

}  // namespace canefollow
