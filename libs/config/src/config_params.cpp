// The parameter table of the robot configuration: every key is declared, documented,
// bounded and cross-checked by its one row (make_param(), config_table.hpp). This file holds
// the top-level keys and the order of the sections; each section's rows are in
// config_params_<section>.cpp. docs/configuration.md, "Adding a key", says how to add one.
#include "config_params.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace canefollow::config_detail {

namespace {

/// The loop rate: [lo, hi]; as a bound also above twice every filter cutoff (whose own rules
/// report a rate too low for them).
auto loop_rate(double lo, double hi) {
  const std::string text = interval('[', lo, hi, ']');
  return Rule{text,
              [lo, hi, text](const Config&, double v) -> Why {
                if (v >= lo && v <= hi) return std::nullopt;
                return "must be in " + text + " Hz";
              },
              [lo, hi](const Config& c) -> MaybeBounds {
                const double cutoff =
                    std::max({c.filter.cutoff_hz, c.control.pid_x.d_cutoff_hz,
                              c.control.pid_y.d_cutoff_hz, c.control.pid_theta.d_cutoff_hz});
                // A frame period no shorter than the exposure (camera_exposure_s).
                const double frames_hz = c.camera_exposure_s > 0 ? 1.0 / c.camera_exposure_s : hi;
                return Bounds{std::max(lo, above(2 * cutoff)), std::min(hi, frames_hz)};
              }};
}
/// A camera's exposure time: at least `lo` s (V4L2's exposure_absolute counts 100 us) and at
/// most the frame period 1 / rate_hz.
auto within_frame_period(double lo) {
  return Rule{"[" + num_text(lo) + ", 1 / rate_hz]",
              [lo](const Config& c, double v) -> Why {
                if (!(v >= lo)) return "must be >= " + num_text(lo) + " s";
                if (!(v * c.rate_hz <= 1.0 + 1e-12)) {
                  return "must be at most the frame period 1 / rate_hz = " +
                         num_text(1.0 / c.rate_hz) + " s";
                }
                return std::nullopt;
              },
              [lo](const Config& c) -> MaybeBounds {
                return Bounds{lo, 1.0 / c.rate_hz};
              }};
}

Table<Config> make_root_table() {
  using Owner = Config;
  Table<Config> t{
      CF_PARAM(method, any_value(),
               "the whole pipeline's method: paper (as published) or improved (the "
               "project's); the finer `auto` switches follow it"),
      CF_PARAM(rate_hz, loop_rate(10, 1000), "control and camera rate (paper: 120), Hz"),
      CF_PARAM(camera_exposure_s, within_frame_period(1e-4),
               "every camera's exposure time (the capture sets it; the simulator's motion "
               "blur follows it), s"),
      CF_PARAM(camera_gain, in_range(-1, 65535),
               "every camera's gain (V4L2 gain control, in the device's units; -1: the "
               "camera's own)"),
      CF_PARAM(align_ticks_to_frames, any_value(),
               "shift the loop's tick phase (at most once a second): by 0.3 periods while a "
               "free-running camera's frames arrive on the tick, none on one tick and two on "
               "the next; else to just after the cameras' arrivals when that shortens the "
               "frames' waits (frames with arrival times)"),
      CF_PARAM(side, any_value(),
               "which side of the user the robot walks on; left mirrors y of the target and "
               "of the detection region"),
      cameras_param(),
  };
  add_perception_params(t);
  add_fusion_params(t);
  add_control_params(t);
  add_base_safety_params(t);
  return t;
}

}  // namespace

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
      {"health", "camera health events (kept apart from the safety events)"},
  };
  return notes;
}

}  // namespace canefollow::config_detail
