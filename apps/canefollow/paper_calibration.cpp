#include "paper_calibration.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

#include "commands.hpp"
#include "data_dir.hpp"

namespace canefollow {

std::filesystem::path paper_calibration_path() {
  return data_dir("config") / "paper-calibrated.yaml";
}

TargetConfig load_paper_calibration(const std::filesystem::path& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const std::exception& e) {
    throw UsageError(
        fmt::format("{}: cannot read the paper-calibrated target offset ({}); "
                    "recompute it with `canefollow experiment calibrate-baseline`",
                    path.string(), e.what()));
  }
  const YAML::Node off = root["target_offset"];
  if (!off || !off.IsMap())
    throw UsageError(fmt::format(
        "{}: target_offset: missing; allowed: a map of x_m, y_m, theta_deg", path.string()));
  auto number = [&](const char* key, double limit, const char* unit) {
    const YAML::Node v = off[key];
    double x = std::nan("");
    std::string text = v ? YAML::Dump(v) : std::string("(missing)");
    try {
      if (v && v.IsScalar()) x = v.as<double>();
    } catch (const std::exception&) {
      x = std::nan("");
    }
    if (!(std::isfinite(x) && std::abs(x) <= limit))
      throw UsageError(
          fmt::format("{}: target_offset.{}: '{}' is not allowed; allowed: [{}, {}] {}",
                      path.string(), key, text, -limit, limit, unit));
    return x;
  };
  TargetConfig t;
  t.x_m = number("x_m", 0.3, "m");
  t.y_m = number("y_m", 0.3, "m");
  t.theta_deg = number("theta_deg", 30.0, "deg");
  return t;
}

TargetConfig target_offset_from(const PooledSignedMean& m, double side_sign) {
  TargetConfig t;
  t.x_m = m.x_m;
  t.y_m = side_sign * m.y_m;
  t.theta_deg = side_sign * m.theta_deg;
  return t;
}

std::vector<TrialOptions> calibration_trials() {
  std::vector<TrialOptions> out;
  for (const char* scenario : {"paper-path", "straight"})
    for (const char* subject : {"P1", "P2", "P4"})
      for (const char* ground : {"asphalt", "brick"})
        for (std::uint64_t seed = 1; seed <= 3; ++seed) {
          TrialOptions t;
          t.scenario = scenario;
          t.subject = subject;
          t.ground = ground;
          t.seed = seed;
          out.push_back(t);
        }
  return out;
}

std::string paper_calibration_yaml(const TargetConfig& offset, const PooledSignedMean& m,
                                   const std::string& world) {
  return fmt::format(
      "# The calibrated paper baseline, `paper-calibrated` (docs/metrics.md): the paper's method\n"
      "# with control.target moved by this constant, the mean signed tracking error (target -\n"
      "# true body, body frame) of the paper's method pooled over every scored tick of the\n"
      "# tuning set's steady walks: paper-path and straight, subjects P1, P2, P4, seeds 1-3,\n"
      "# asphalt and brick (docs/experiments.md). x_m, y_m as control.target gives them (side:\n"
      "# right; mirrored for side: left). Written by `canefollow experiment calibrate-baseline`.\n"
      "target_offset:\n"
      "  x_m: {:.5f}\n"
      "  y_m: {:.5f}\n"
      "  theta_deg: {:.4f}\n"
      "computed_from:\n"
      "  trials: {}\n"
      "  samples: {}\n"
      "  world: {}\n",
      offset.x_m, offset.y_m, offset.theta_deg, m.trials, m.samples, world);
}

void write_text_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out)
    throw std::runtime_error(
        fmt::format("cannot write {}: {}", path.string(), std::strerror(errno)));
}

}  // namespace canefollow
