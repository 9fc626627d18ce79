// The rows of filter.*, control.* and limits.*, with the rules between their keys.
#include <algorithm>
#include <string>
#include <vector>

#include "config_params.hpp"

namespace canefollow::config_detail {

namespace {

/// A frequency of a discrete filter run at rate_hz: at least `lo` and below the Nyquist
/// frequency.
auto below_nyquist(double lo) {
  return Rule{std::string(1, '[') + num_text(lo) + ", rate_hz / 2)",
              [lo](const Config& c, double v) -> Why {
                if (v < lo) return "must be >= " + num_text(lo) + " Hz";
                if (v >= c.rate_hz / 2) {
                  return "must be below rate_hz / 2 = " + num_text(c.rate_hz / 2) + " Hz";
                }
                return std::nullopt;
              },
              [lo](const Config& c) -> MaybeBounds {
                return Bounds{lo, below(c.rate_hz / 2)};
              }};
}
/// limits.max_accel_mps2: [lo, hi]; as a bound also at least limits.stop_decel_mps2 (whose
/// rule reports it above).
auto max_accel(double lo, double hi) {
  const std::string text = interval('[', lo, hi, ']');
  return Rule{text,
              [lo, hi, text](const Config&, double v) -> Why {
                if (v >= lo && v <= hi) return std::nullopt;
                return "must be in " + text;
              },
              [lo, hi](const Config& c) -> MaybeBounds {
                return Bounds{std::max(lo, c.limits.stop_decel_mps2), hi};
              }};
}
/// limits.stop_decel_mps2: [lo, limits.max_accel_mps2] (the command limiter brakes no harder
/// than it may accelerate).
auto stop_decel(double lo) {
  return Rule{std::string(1, '[') + num_text(lo) + ", limits.max_accel_mps2]",
              [lo](const Config& c, double v) -> Why {
                if (v < lo) return "must be >= " + num_text(lo);
                if (v > c.limits.max_accel_mps2) {
                  return "must be <= limits.max_accel_mps2 = " + num_text(c.limits.max_accel_mps2);
                }
                return std::nullopt;
              },
              [lo](const Config& c) -> MaybeBounds {
                return Bounds{lo, c.limits.max_accel_mps2};
              }};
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
  table.push_back(make_param<Owner>(key + ".kp", field(&PidAxisConfig::kp), in_range(0, 100),
                                    "proportional gain, " + gain));
  table.push_back(make_param<Owner>(key + ".ki", field(&PidAxisConfig::ki), in_range(0, 100),
                                    "integral gain, " + gain + " s"));
  table.push_back(make_param<Owner>(key + ".kd", field(&PidAxisConfig::kd), in_range(0, 10),
                                    "derivative gain, " + out_unit + " per " + err_unit + "/s"));
  table.push_back(make_param<Owner>(key + ".d_cutoff_hz", field(&PidAxisConfig::d_cutoff_hz),
                                    below_nyquist(0.1),
                                    "cutoff of the first-order filter on the derivative, Hz"));
  table.push_back(make_param<Owner>(key + ".i_limit", field(&PidAxisConfig::i_limit),
                                    in_range(0, 10),
                                    "cap on |integral contribution| (anti-windup), " + out_unit));
  table.push_back(make_param<Owner>(key + ".out_limit", field(&PidAxisConfig::out_limit),
                                    in_range(0.01, 10), "cap on |output|, " + out_unit));
}

}  // namespace

void add_control_params(Table<Config>& t) {
  using Owner = Config;
  const Table<Config> head{
      CF_PARAM(filter.order, in_range(1, 8), "order of the Butterworth low-pass on P_hc"),
      CF_PARAM(filter.cutoff_hz, below_nyquist(0.1),
               "cutoff of the Butterworth low-pass on P_hc (the paper's 100 Hz at 120 Hz is "
               "above Nyquist), Hz"),
      CF_PARAM(control.target.x_m, in_range(-2, 2),
               "following rule: the person's x in the body frame, m"),
      CF_PARAM(control.target.y_m, in_range(-2, 2),
               "following rule: the person's y, for side right (mirrored for left), m"),
      CF_PARAM(control.target.theta_deg, in_range(-180, 180),
               "following rule: the person's heading, for side right (mirrored for left), deg"),
  };
  t.insert(t.end(), head.begin(), head.end());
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
      CF_PARAM(control.latency_s, in_range(0, 1),
               "latency compensation: command to wheel response, s"),
      CF_PARAM(control.envelope, any_value(),
               "motion envelope: cap the command to what the person's estimated motion explains "
               "(auto: improved)"),
      CF_PARAM(control.envelope_speed_margin_mps, in_range(0.01, 5),
               "motion envelope: |(vx, vy)| at most the person's speed plus the turn about the "
               "target plus this, m/s"),
      CF_PARAM(control.envelope_wz_margin_radps, in_range(0.01, 20),
               "motion envelope: |wz| at most the person's turn rate plus this, rad/s"),
      CF_PARAM(limits.max_speed_mps, in_range(0.01, 5), "cap on |(vx, vy)|, m/s"),
      CF_PARAM(limits.max_wz_radps, in_range(0.01, 20), "cap on |wz|, rad/s"),
      CF_PARAM(limits.max_accel_mps2, max_accel(0.01, 20), "cap on the linear acceleration, m/s^2"),
      CF_PARAM(limits.max_alpha_radps2, in_range(0.01, 100),
               "cap on the angular acceleration, rad/s^2"),
      CF_PARAM(limits.max_jerk_mps3, in_range(0.1, 1000), "cap on the linear jerk, m/s^3"),
      CF_PARAM(limits.max_angular_jerk_radps3, in_range(0.1, 10000),
               "cap on the angular jerk, rad/s^3"),
      CF_PARAM(limits.stop_decel_mps2, stop_decel(0.01),
               "deceleration of the controlled stop (person lost or stopped), m/s^2"),
  };
  t.insert(t.end(), rest.begin(), rest.end());
}

}  // namespace canefollow::config_detail
