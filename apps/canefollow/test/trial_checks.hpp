#pragma once
// Checks over a trial's log.csv shared by the end-to-end tests: the commanded motion within
// the configured limits (spec/system.md section 6), speeds from the ground-truth poses.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "canefollow/config/config.hpp"
#include "e2e_util.hpp"

namespace canefollow::e2e {

/// Commanded translation speed |(cmd_vx, cmd_vy)| per row.
inline std::vector<double> commanded_speed(const Csv& log) {
  const std::vector<double> vx = log.column("cmd_vx_mps");
  const std::vector<double> vy = log.column("cmd_vy_mps");
  std::vector<double> out(vx.size());
  for (std::size_t i = 0; i < vx.size(); ++i) out[i] = std::hypot(vx[i], vy[i]);
  return out;
}

/// |v_k - v_{k-1}| / dt of the commanded translation, per row (0 for the first).
inline std::vector<double> commanded_accel(const Csv& log, double dt_s) {
  const std::vector<double> vx = log.column("cmd_vx_mps");
  const std::vector<double> vy = log.column("cmd_vy_mps");
  std::vector<double> out(vx.size(), 0.0);
  for (std::size_t i = 1; i < vx.size(); ++i)
    out[i] = std::hypot(vx[i] - vx[i - 1], vy[i] - vy[i - 1]) / dt_s;
  return out;
}

/// The ticks are the configured period apart (so dt = 1 / rate_hz may be used exactly).
inline void expect_uniform_ticks(const Csv& log, const Config& cfg) {
  const std::vector<double> t = log.column("t_s");
  double worst = 0.0;
  for (std::size_t i = 1; i < t.size(); ++i)
    worst = std::max(worst, std::abs(t[i] - t[i - 1] - cfg.dt_s()));
  EXPECT_LT(worst, 1e-6) << "tick spacing differs from 1 / rate_hz";
}

/// In every row, the commanded speed is within limits.max_speed_mps and the commanded
/// acceleration within limits.max_accel_mps2; the wheel commands are finite.
inline void expect_within_limits(const Csv& log, const Config& cfg, const std::string& what) {
  expect_uniform_ticks(log, cfg);
  const std::vector<double> v = commanded_speed(log);
  const std::vector<double> a = commanded_accel(log, cfg.dt_s());
  const std::vector<double> t = log.column("t_s");
  double v_max = 0.0, a_max = 0.0, t_v = 0.0, t_a = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    ASSERT_TRUE(std::isfinite(v[i])) << what << ": non-finite command at t = " << t[i];
    if (v[i] > v_max) {
      v_max = v[i];
      t_v = t[i];
    }
    if (a[i] > a_max) {
      a_max = a[i];
      t_a = t[i];
    }
  }
  for (const char* w : {"cmd_w1_radps", "cmd_w2_radps", "cmd_w3_radps", "cmd_w4_radps"})
    for (double x : log.column(w)) ASSERT_TRUE(std::isfinite(x)) << what << ": " << w;
  // The log's %.9g rounds each component of a 2 m/s command by up to 1e-8 m/s (measured
  // 2.0000000036 at the speed limit).
  EXPECT_LE(v_max, cfg.limits.max_speed_mps + 2e-8) << what << " at t = " << t_v;
  // The log's %.9g rounds a speed of ~1 m/s by up to 5e-9: a difference over one tick of
  // 1/120 s carries up to ~1.7e-6 m/s^2 of rounding (measured 1.07e-6 over the limit).
  EXPECT_LE(a_max, cfg.limits.max_accel_mps2 + 2e-6) << what << " at t = " << t_a;
}

/// Ground-truth robot speed in the world, averaged over `window_s`, ending at each row
/// (NaN for the first rows).
inline std::vector<double> true_robot_speed(const Csv& log, double window_s, double dt_s) {
  const std::vector<double> x = log.column("robot_world_x_m");
  const std::vector<double> y = log.column("robot_world_y_m");
  const auto k = static_cast<std::size_t>(std::lround(window_s / dt_s));
  std::vector<double> out(x.size(), std::nan(""));
  for (std::size_t i = k; i < x.size(); ++i)
    out[i] = std::hypot(x[i] - x[i - k], y[i] - y[i - k]) / (static_cast<double>(k) * dt_s);
  return out;
}

/// The same for the person's pelvis.
inline std::vector<double> true_person_speed(const Csv& log, double window_s, double dt_s) {
  const std::vector<double> x = log.column("person_world_x_m");
  const std::vector<double> y = log.column("person_world_y_m");
  const auto k = static_cast<std::size_t>(std::lround(window_s / dt_s));
  std::vector<double> out(x.size(), std::nan(""));
  for (std::size_t i = k; i < x.size(); ++i)
    out[i] = std::hypot(x[i] - x[i - k], y[i] - y[i - k]) / (static_cast<double>(k) * dt_s);
  return out;
}

/// Largest and mean of `v` over the rows with t in [t0, t1] (NaN rows skipped).
struct Range {
  double max = 0.0, mean = 0.0, min = 0.0;
  int n = 0;
};
inline Range range_over(const Csv& log, const std::vector<double>& v, double t0, double t1) {
  const std::vector<double> t = log.column("t_s");
  Range r;
  r.min = 1e300;
  r.max = -1e300;
  double sum = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (t[i] < t0 || t[i] > t1 || !std::isfinite(v[i])) continue;
    r.max = std::max(r.max, v[i]);
    r.min = std::min(r.min, v[i]);
    sum += v[i];
    ++r.n;
  }
  r.mean = r.n > 0 ? sum / static_cast<double>(r.n) : std::nan("");
  return r;
}

}  // namespace canefollow::e2e
