// The rows of base.*, safety.* and health.*, with the rules between their keys.
#include <array>
#include <string>
#include <vector>

#include "config_params.hpp"

namespace canefollow::config_detail {

namespace {

/// safety.handle_force_release_n: [lo, safety.handle_force_limit_n) (the supervisor needs a
/// release > 0 and not above the limit).
auto release_below_limit(double lo) {
  return Rule{std::string(1, '[') + num_text(lo) + ", safety.handle_force_limit_n)",
              [lo](const Config& c, double v) -> Why {
                if (v < lo) return "must be >= " + num_text(lo) + " N";
                if (v >= c.safety.handle_force_limit_n) {
                  return "must be below safety.handle_force_limit_n = " +
                         num_text(c.safety.handle_force_limit_n) + " N";
                }
                return std::nullopt;
              },
              [lo](const Config& c) -> MaybeBounds {
                return Bounds{lo, below(c.safety.handle_force_limit_n)};
              }};
}
/// safety.handle_force_limit_n: [lo, hi]; as a bound also above the release threshold (whose
/// rule reports it not below).
auto force_limit(double lo, double hi) {
  const std::string text = interval('[', lo, hi, ']');
  return Rule{text,
              [lo, hi, text](const Config&, double v) -> Why {
                if (v >= lo && v <= hi) return std::nullopt;
                return "must be in " + text + " N";
              },
              [lo, hi](const Config& c) -> MaybeBounds {
                return Bounds{std::max(lo, above(c.safety.handle_force_release_n)), hi};
              }};
}

/// The standard termios rates of the serial port (backends/serial/src/serial_port.cpp;
/// serial_test checks the two lists agree).
constexpr std::array<int, 16> kSerialBauds{9600,    19200,   38400,   57600,  115200,  230400,
                                           460800,  500000,  576000,  921600, 1000000, 1152000,
                                           1500000, 2000000, 3000000, 4000000};
auto serial_baud() {
  std::string allowed;
  for (int b : kSerialBauds) allowed += (allowed.empty() ? "" : ", ") + std::to_string(b);
  return Rule{"one of: " + allowed,
              [allowed](const auto&, int v) -> Why {
                for (int b : kSerialBauds) {
                  if (v == b) return std::nullopt;
                }
                return "is not a standard serial rate (allowed: " + allowed + ")";
              },
              fixed_bounds(kSerialBauds.front(), kSerialBauds.back())};
}

}  // namespace

void add_base_safety_params(Table<Config>& t) {
  using Owner = Config;
  const Table<Config> rows{
      CF_PARAM(base.wheel_radius_m, in_range(0.01, 1), "eq. 12 r: Mecanum wheel radius, m"),
      CF_PARAM(base.a_plus_b_m, in_range(0.05, 5),
               "eq. 12 a + b: half wheelbase plus half track, m"),
      CF_PARAM(base.max_wheel_radps, in_range(0.1, 1000), "cap on each wheel's speed, rad/s"),
      // 500: the firmware's cap, firmware::kMaxCommandTimeoutMs (config_test checks they agree).
      CF_PARAM(base.command_timeout_ms, in_range(1, 500),
               "WHEEL_CMD timeout_ms: the MCU stops the wheels after this silence, ms"),
      CF_PARAM(base.serial.port, non_empty(), "serial device of the microcontroller link"),
      CF_PARAM(base.serial.baud, serial_baud(), "serial baud rate, bit/s"),
      CF_PARAM(safety.lost_timeout_s, in_range(0.01, 60),
               "no leg detected this long: controlled stop, s"),
      CF_PARAM(safety.reacquire_s, in_range(0.001, 60),
               "both legs seen this long before following again, s"),
      CF_PARAM(safety.reacquire_max_gap_s, in_range(0.001, 10),
               "longest detection gap that does not break the reacquire run, s"),
      CF_PARAM(safety.handle_force_limit_n, force_limit(1, 2000),
               "handle load (magnitude of the 3-axis force) that brakes and holds the robot, N"),
      CF_PARAM(safety.handle_force_release_n, release_below_limit(1),
               "the handle load must fall below this to release the hold, N"),
      CF_PARAM(safety.link_timeout_s, in_range(0.001, 10),
               "STATUS silence that counts as a lost link, s"),
      CF_PARAM(safety.link_giveup_s, above_up_to(0, 60),
               "a lost link not back this long (the serial base reconnects meanwhile) ends the "
               "run, exit 1, s"),
      CF_PARAM(safety.resume_window_s, in_range(0, 60),
               "after following resumes from a stop, the catch-up cap holds at least this long, "
               "then until caught up, s"),
      CF_PARAM(safety.catchup_margin_mps, above_up_to(0, 5),
               "the catch-up cap: the person's estimated speed plus this, m/s"),
      CF_PARAM(health.frame_timeout_s, above_up_to(0, 60),
               "a camera that delivers no frame this long raises a health event, s"),
      CF_PARAM(health.no_tags_timeout_s, above_up_to(0, 600),
               "a camera that yields no tag this long while a leg is in its view raises a "
               "health event, s"),
      CF_PARAM(health.leg_recent_s, above_up_to(0, 10),
               "a leg counts as in a camera's view only while some camera detected it this "
               "recently, s"),
      CF_PARAM(health.max_range_m, above_up_to(0, 20),
               "a leg farther than this from a camera is not in its view, m"),
      CF_PARAM(health.max_view_angle_deg, above_up_to(0, 90),
               "a leg is in a camera's view only when one of its tags faces the camera within "
               "this angle, deg"),
      CF_PARAM(health.view_margin_px, in_range(0, 200),
               "a leg projected closer than this to the image border is not in its view, px"),
  };
  t.insert(t.end(), rows.begin(), rows.end());
}

}  // namespace canefollow::config_detail
