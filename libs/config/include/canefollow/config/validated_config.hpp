#pragma once
// A configuration that has passed the parameter table's checks (libs/config/src/
// config_params*.cpp, the one owner of every key's range and cross-checks). Only validate()
// builds one; load_config() and config_from_yaml_string() return one. The libraries take the
// Config inside and assert (in debug builds) what the table guarantees instead of checking it
// a second time.
#include <stdexcept>
#include <utility>

#include "canefollow/config/config.hpp"

namespace canefollow {

/// Bad configuration input: a one-line message that names the key path, the value and what
/// is allowed, e.g. `config: filter.cutoff_hz = 100 must be below rate_hz / 2 = 60 Hz`.
/// The CLI turns it into exit status 2.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ValidatedConfig;

/// Checks every value against its allowed range and the rules between keys (cutoff below
/// half the rate, principal point inside the image, tag ids on one leg only, ...): the
/// table's checks, the only ones. Throws ConfigError naming the key, the value and the
/// allowed range on the first violation; else returns the configuration as validated.
ValidatedConfig validate(const Config& cfg);

/// A Config that validate() accepted. Read-only: to change a key, copy the Config, change
/// it and validate the copy.
class ValidatedConfig {
 public:
  const Config& get() const { return cfg_; }
  const Config& operator*() const { return cfg_; }
  const Config* operator->() const { return &cfg_; }
  /// Wherever a Config is wanted (a library's constructor, a copy to change).
  operator const Config&() const { return cfg_; }  // NOLINT(google-explicit-constructor)

 private:
  explicit ValidatedConfig(Config cfg) : cfg_(std::move(cfg)) {}
  friend ValidatedConfig validate(const Config& cfg);
  Config cfg_;
};

}  // namespace canefollow
