// What the parameter table tells about its keys: validate(), the documented key list
// (docs/configuration.md) and each numeric key's allowed range (for tests and tools).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "canefollow/config/config_yaml.hpp"
#include "config_params.hpp"

namespace canefollow {

using namespace config_detail;

ValidatedConfig validate(const Config& cfg) {
  check_all(root_table(), cfg, "");
  return ValidatedConfig(cfg);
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

std::vector<NumericKeyLimits> numeric_key_limits(const Config& cfg) {
  std::vector<NumericKeyLimits> out;
  auto add = [&out](const std::string& key, bool integer, Bounds b, auto set) {
    if (integer) b = {std::ceil(b.lo), std::floor(b.hi)};
    out.push_back({key, integer, b.lo, b.hi, set});
  };
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& p : root_table()) {
    if (p.set_number) {
      // A numeric row without bounds reports an empty range, which numeric_key_limits'
      // test refuses: every numeric key has a physical bound.
      add(p.key, p.integer, p.bounds(cfg).value_or(Bounds{inf, -inf}), p.set_number);
    }
    if (p.key != "cameras") continue;
    for (const auto& c : camera_table()) {
      if (!c.set_number) continue;
      // The range every camera allows; image sides also keep the decimated image large enough.
      Bounds b{-inf, inf};
      for (const auto& cam : cfg.cameras) {
        const Bounds one = c.bounds(cam).value_or(Bounds{inf, -inf});
        b = {std::max(b.lo, one.lo), std::min(b.hi, one.hi)};
      }
      if (c.key == "width" || c.key == "height") {
        b.lo = std::max(b.lo, static_cast<double>(min_image_px(cfg.detector.decimate)));
      }
      add("cameras[]." + c.key, c.integer, b, [set = c.set_number](Config& config, double v) {
        for (auto& cam : config.cameras) set(cam, v);
      });
    }
  }
  return out;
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
