// The short table printed after a trial (sim_trial.hpp's summary_table).
#include <fmt/format.h>

#include <cmath>
#include <string>

#include "sim_trial.hpp"

namespace canefollow {

namespace {

/// The tails of `tracking`, the stops and stumbles and the users lost (docs/metrics.md).
std::string transients_table(const TrialResult& r, bool never_acquired) {
  if (!r.follows) return "";
  std::string out;
  const ErrorStats& t = r.overall.tracking;
  if (!never_acquired && t.samples > 0) {
    out += fmt::format(
        "\n  tracking: |theta| p95 {:.2f}, max {:.2f} deg; less its mean ({:.2f}, {:.2f}) cm, "
        "|xy| {:.2f} cm\n",
        t.theta_p95_deg, t.theta_max_deg, 100 * t.x_mean_m, 100 * t.y_mean_m,
        100 * t.xy_mean_offset_removed_m);
  }
  const TransientSummary& ts = r.transient_summary;
  if (ts.events > 0) {
    out += fmt::format("  {} stops, {} stumbles: max overshoot {:.1f} cm; ", ts.stops, ts.stumbles,
                       100 * ts.max_overshoot_m);
    out += ts.not_recovered > 0
               ? fmt::format("{} never back under 5 cm for 0.5 s\n", ts.not_recovered)
               : fmt::format("back under 5 cm within {:.2f} s\n", ts.max_recovery_s);
    constexpr std::size_t kListed = 12;
    for (std::size_t i = 0; i < r.transients.size() && i < kListed; ++i) {
      const TransientRecord& e = r.transients[i];
      out += fmt::format("    t = {:7.2f} s  {:<7s}  overshoot {:5.1f} cm, back under 5 cm {}\n",
                         e.t_s, e.kind, 100 * e.overshoot_m,
                         std::isfinite(e.recovery_s) ? fmt::format("after {:.2f} s", e.recovery_s)
                                                     : std::string("never"));
    }
    if (r.transients.size() > kListed)
      out += fmt::format("    ... {} more in summary.json\n", r.transients.size() - kListed);
  }
  if (!r.user_lost_t_s.empty()) {
    std::string times;
    for (double x : r.user_lost_t_s) times += fmt::format(" {:.2f}", x);
    out += fmt::format("  USER LOST {} times (t ={} s)\n", r.user_lost_t_s.size(), times);
  }
  if (r.user_lost_sensing_events > 0)
    out += fmt::format("  person lost {} times while the scenario hid them (not user_lost)\n",
                       r.user_lost_sensing_events);
  return out;
}

}  // namespace

std::string summary_table(const TrialResult& r) {
  std::string out = fmt::format(
      "canefollow sim: {} / {} / {} / method {} / {} / seed {}\n"
      "  {:.1f} s, {:.1f} m at {:.2f} m/s; legs detected on {:.1f} % (left) and {:.1f} % (right) "
      "of {} ticks\n\n",
      r.scenario, r.subject, r.ground, r.method, r.sensing, r.seed, r.duration_s, r.distance_m,
      r.mean_speed_mps, 100.0 * r.left_leg_rate, 100.0 * r.right_leg_rate, r.frames);
  // A person never acquired was never followed: errors against them measure nothing.
  const bool never_acquired = r.follows && !r.acquired;
  if (never_acquired) {
    out += fmt::format(
        "  NEVER ACQUIRED: the person was not seen steadily in {:.1f} s and never followed; "
        "no tracking errors to report\n",
        r.duration_s);
  } else {
    out +=
        fmt::format("  {:<22s} {:>9s} {:>9s} {:>11s} {:>10s} {:>9s} {:>9s}\n", "error (mean abs)",
                    "x (cm)", "y (cm)", "theta (deg)", "|xy| (cm)", "p95 |xy|", "max |xy|");
  }
  auto line = [&](const std::string& name, const ErrorStats& s) {
    if (never_acquired) return;
    out += fmt::format("  {:<22s} {:9.2f} {:9.2f} {:11.2f} {:10.2f} {:9.2f} {:9.2f}\n", name,
                       100 * s.x_mean_abs_m, 100 * s.y_mean_abs_m, s.theta_mean_abs_deg,
                       100 * s.xy_mean_m, 100 * s.xy_p95_m, 100 * s.xy_max_m);
  };
  if (r.overall.tracking.samples > 0) {
    line("tracking (true body)", r.overall.tracking);
    line("tracking_pointfoot", r.overall.tracking_pointfoot);
    line("tracking_self", r.overall.tracking_self);
  }
  if (r.estimation.samples > 0) line("estimation (raw P_hc)", r.estimation);
  for (const SegmentResult& s : r.segments)
    if (s.errors.tracking.samples > 0) line("  segment " + s.name, s.errors.tracking);
  out += transients_table(r, never_acquired);
  out += fmt::format(
      "\n  paper, outdoors (tracking_self): x < 4.1 cm, y < 4.4 cm, theta < 12.9 deg\n"
      "  max commanded speed {:.2f} m/s, accel {:.2f} m/s^2; {} safety events; "
      "{:.1f}x real time ({:.2f} s wall)\n",
      r.max_speed_mps, r.max_accel_mps2, r.events.size(), r.realtime_factor, r.wall_s);
  for (const SafetyEventRecord& e : r.events)
    out += fmt::format("    t = {:7.2f} s  {} -> {}  ({})\n", e.t_s, e.from, e.to, e.cause);
  if (!r.health_events.empty())
    out += fmt::format("  {} camera health events:\n", r.health_events.size());
  for (const HealthEventRecord& e : r.health_events)
    out += fmt::format("    t = {:7.2f} s  {}\n", e.t_s, e.message);
  if (r.loop.overruns > 0 || r.loop.stalls > 0)
    out += fmt::format("  loop: {} overruns, {} stalls in {} ticks, max {:.1f} ms late\n",
                       r.loop.overruns, r.loop.stalls, r.loop.ticks, 1e3 * r.loop.max_late_s);
  if (!r.velocity_tracking.empty()) {
    out += "\n  Test 1, velocity tracking (mean |commanded - realised|):\n";
    for (const VelocitySegmentResult& v : r.velocity_tracking)
      out += fmt::format("    {:>3s} amplitude {:4.2f} at {:3.1f} Hz: {:6.3f} {}\n", v.axis,
                         v.amplitude, v.frequency_hz, v.mean_abs_error,
                         v.axis == "yaw" ? "rad/s" : "m/s");
    out += "    paper, worst case (1.5 m/s, 0.5 Hz): 0.107 m/s (x), 0.105 m/s (y), 0.246 rad/s\n";
  }
  return out;
}

}  // namespace canefollow
