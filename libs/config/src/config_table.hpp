#pragma once
// The parameter table: one row (Param) per key, built by make_param() from a key path, a
// member accessor, a rule (config_rules.hpp) and a one-line description; loading, emitting
// and checking a map of rows. The rows themselves are in config_params*.cpp.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "config_rules.hpp"

namespace canefollow::config_detail {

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
  // Numeric keys (numbers and lists of numbers) only: the range the rule allows given the
  // other keys, and a setter of the value (of every element of a list).
  std::function<MaybeBounds(const Owner&)> bounds;
  std::function<void(Owner&, double)> set_number;
  bool integer = false;
  bool optional = false;  // a list element's key it may leave out (cameras[].device)
};

template <class Owner>
using Table = std::vector<Param<Owner>>;

/// A parameter of a field type with a Codec. `get` is a generic accessor
/// `[](auto& o) -> auto& { return o.member; }`, used on both const and mutable owners.
template <class Owner, class Get, class F, class B>
Param<Owner> make_param(std::string key, Get get, Rule<F, B> rule, std::string description) {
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
  if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>) {
    p.set_number = [get](Owner& o, double v) { get(o) = static_cast<T>(v); };
    p.integer = std::is_same_v<T, int>;
  } else if constexpr (std::is_same_v<T, RangeConfig>) {
    p.set_number = [get](Owner& o, double v) { get(o) = {v, v}; };
  } else if constexpr (std::is_same_v<T, Vec3> || std::is_same_v<T, std::array<double, 5>>) {
    p.set_number = [get](Owner& o, double v) {
      for (double& x : get(o)) x = v;
    };
  }
  if (p.set_number) p.bounds = [bounds = rule.bounds](const Owner& o) { return bounds(o); };
  return p;
}

#define CF_KEY(key_path, member, rule, description) \
  make_param<Owner>(                                \
      key_path, [](auto& o) -> auto& { return o.member; }, rule, description)
#define CF_PARAM(member, rule, description) CF_KEY(#member, member, rule, description)

template <class Owner>
Param<Owner> optional_param(Param<Owner> p) {
  p.optional = true;
  return p;
}

// ---------------------------------------------------------------------------------------------
// Loading and emitting a map of a table

inline std::vector<std::string> split_key(const std::string& key) {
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
    if (!kv.first.IsScalar()) {
      fail((here.empty() ? std::string("a key of the top level") : "a key under '" + here + "'") +
           " is not a plain name");
    }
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

}  // namespace canefollow::config_detail
