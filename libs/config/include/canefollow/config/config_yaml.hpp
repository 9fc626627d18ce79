#pragma once
// The robot configuration file (spec/interfaces.md, "The robot configuration").
//
// Every parameter is declared once, by its row in the parameter table (src/config_params*.cpp:
// key path, member, type, allowed range, one-line description); loading, emitting,
// validation (validated_config.hpp) and describe_config_keys() are all driven by that table. The
// YAML layout mirrors the structs of config.hpp: nested maps, `cameras` a list of maps. A file
// overrides only the keys it names, on top of default_config(); a `cameras` list replaces the
// default list entirely, and each camera in it must give every camera key. An empty file (or one
// with only comments) is the default configuration. An unknown key at any level is an error.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/config/validated_config.hpp"

namespace canefollow {

/// Reads, parses and validates a configuration file. Throws ConfigError for a missing or
/// unreadable file, a YAML syntax error (with its line), an unknown key, a wrong type or
/// a value out of range.
ValidatedConfig load_config(const std::string& path);

/// Like load_config() on the text of a file.
ValidatedConfig config_from_yaml_string(const std::string& yaml);

/// The full configuration as YAML: every key with its value and a comment giving its unit
/// and meaning. Floats use the shortest representation that reads back bit-identical, so
/// config_from_yaml_string(config_to_yaml(c)) equals c field by field.
std::string config_to_yaml(const Config& cfg);

/// One documented key of the table.
struct ConfigKeyInfo {
  std::string key;            // dotted path; camera keys as `cameras[].fx`
  std::string type;           // e.g. `float`, `int`, `[x, y, z] float`, `paper | improved`
  std::string default_value;  // in the default configuration, as written in YAML
  std::string range;          // what validate() allows
  std::string description;    // meaning and unit
};

/// Every key of the configuration, in file order.
std::vector<ConfigKeyInfo> config_keys();

/// config_keys() as a Markdown table (a header, then one row per key: key, type, default,
/// range, description); docs/configuration.md embeds it.
std::string describe_config_keys();

/// A read-only view of one numeric row of the table (a number, or a list of numbers whose
/// elements share one range), for tests and tools.
struct NumericKeyLimits {
  std::string key;       // dotted path; camera keys as `cameras[].fx`
  bool integer = false;  // an int key: min and max are whole numbers
  // The smallest and largest value validate() allows with the other keys as in the config
  // given to numeric_key_limits() (open ends: the nearest allowed double).
  double min = 0.0;
  double max = 0.0;
  // Sets the key in a config (every element of a list, on every camera for camera keys).
  std::function<void(Config&, double)> set;
};

/// Every numeric key of the table with its allowed range given the other keys of `cfg`.
std::vector<NumericKeyLimits> numeric_key_limits(const Config& cfg);

/// The largest configuration or scenario file read, bytes (1 MiB: the full configuration
/// is about 20 kB). A larger file, or one that is not a regular file (a FIFO, a device),
/// is refused before it is read.
inline constexpr std::uintmax_t kMaxInputFileBytes = 1024 * 1024;

/// Reads a configuration or scenario file whole. Throws std::runtime_error for a missing,
/// non-regular, too large or unreadable file, with a message naming it, e.g.
/// `cannot read 'x.yaml': not a regular file (a FIFO)`; the loaders put their own prefix.
std::string read_input_file(const std::string& path);

/// Parses YAML text that must hold at most one document (none: a null node) with no
/// duplicate key in any map. Throws std::runtime_error naming `source`, the line and what
/// is wrong (a syntax error, a second document, a duplicate key).
YAML::Node load_single_yaml_document(const std::string& text, const std::string& source);

}  // namespace canefollow
