// The fault-injection matrix (issue 13, "Fuzzing, faults and load"): one row per fault, each a
// `canefollow sim` trial on a scenario this test writes (the fault events of
// docs/scenarios.md), checked for the safe state it must reach, the timing of each transition
// against its configured timeout, and for every row alike: no NaN in any command, the
// commanded speed and acceleration within the limits through the fault (the acceleration over
// the world's time, which a stalled or jumping host clock does not advance alike), the wheels
// cut while in fault, the robot truly at rest while cut, every start after a cut, a stall or a
// watchdog trip a ramp from the measured speed, no motion while stopped, and, once the fault
// has cleared, following again only after a steady reacquire (reacquire_s of detections after
// the fault, not through it) and within the catch-up speed bound.
//
// Every row's walk is the same: a straight 60 m at P1's 1.02 m/s from 2 s; the fault at
// T = 8 s while following at walking speed; the person stops at 9 s for 4 s (standing from
// about 9.8 s to 13 s), so they are still in view when a fault of 0.5-1 s has cleared.
// The numbers come from default_config() (config.hpp) and the firmware's defaults
// (firmware/config.hpp: a STATUS every 2 x 2 ms = 4 ms), the camera latency from
// spec/simulation.md (sim::CameraSensingParameters: 20 +- 4 ms, +- 0.5 ms jitter).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/firmware/config.hpp"
#include "canefollow/kinematics/mecanum.hpp"
#include "canefollow/sim/geometric_cameras.hpp"
#include "e2e_util.hpp"

namespace canefollow::e2e {
namespace {

namespace fs = std::filesystem;

constexpr double kFaultT = 8.0;  // every row's fault starts here (scenario time, s)
constexpr double kTol = 1e-3;    // summary.json prints event times with 4 decimals

struct Event {
  double t_s = 0.0;
  std::string from, to, cause;
};

struct Trial {
  Config cfg = default_config();
  RunResult run;
  Json summary;
  Csv log;
  std::vector<Event> events;
  std::string events_text;
};

// The timing constants of the checks (see the file's comment for their sources).
struct Timing {
  Config cfg = default_config();
  double dt_s = cfg.dt_s();        // 1 / 120 Hz
  double status_period_s = 1e-6 *  // 4 ms
                           static_cast<double>(firmware::FirmwareConfig{}.control_period_us *
                                               firmware::FirmwareConfig{}.status_divider);
  double latency_max_s = sim::CameraSensingParameters{}.latency_s +
                         sim::CameraSensingParameters{}.camera_latency_spread_s +
                         sim::CameraSensingParameters{}.frame_jitter_s;  // 24.5 ms
};

std::string scenario_text(const std::string& name, const std::string& events) {
  return "name: fault-" + name +
         "\n"
         "description: \"fault matrix row " +
         name +
         "\"\n"
         "path:\n"
         "  - {name: straight, type: line, length_m: 60.0}\n"
         "speed: {mode: subject, trial: path1}\n"
         "start_delay_s: 2.0\n"
         "events:\n"
         "  - {type: stop, t_s: 9.0, duration_s: 4.0}\n" +
         events;
}

Trial run_row(const std::string& name, const std::string& events, double duration_s) {
  Trial t;
  const fs::path dir = fresh_dir("fault_" + name);
  write_text(dir / "scenario.yaml", scenario_text(name, events));
  t.run = run_canefollow("sim --scenario scenario.yaml --duration " + std::to_string(duration_s) +
                             " --quiet --no-figures --out trial",
                         dir);
  if (!fs::exists(dir / "trial" / "summary.json")) return t;
  t.summary = Json::parse(read_text(dir / "trial" / "summary.json"));
  t.log = Csv::load(dir / "trial" / "log.csv");
  for (const Json& e : t.summary["safety"]["events"].items) {
    t.events.push_back({e["t_s"].number, e["from"].text, e["to"].text, e["cause"].text});
    t.events_text += "  t = " + std::to_string(e["t_s"].number) + " " + e["from"].text + " -> " +
                     e["to"].text + " (" + e["cause"].text + ")\n";
  }
  return t;
}

/// The first change of state (from != to) into `to` at or after t0.
std::optional<Event> first_change_to(const Trial& t, const std::string& to, double t0) {
  for (const Event& e : t.events)
    if (e.from != e.to && e.to == to && e.t_s >= t0 - kTol) return e;
  return std::nullopt;
}

/// The changes of state (self-transitions, which record something seen, left out) from t0.
std::vector<Event> changes_from(const Trial& t, double t0) {
  std::vector<Event> out;
  for (const Event& e : t.events)
    if (e.from != e.to && e.t_s >= t0 - kTol) out.push_back(e);
  return out;
}

/// The states visited from t0 match `expected` in order; an entry ending in '?' may be absent.
void expect_states(const Trial& t, double t0, const std::vector<std::string>& expected) {
  const std::vector<Event> got = changes_from(t, t0);
  std::size_t g = 0;
  for (std::string want : expected) {
    const bool optional = !want.empty() && want.back() == '?';
    if (optional) want.pop_back();
    if (g < got.size() && got[g].to == want) {
      ++g;
    } else if (!optional) {
      ADD_FAILURE() << "expected the state sequence from t = " << t0 << " to reach '" << want
                    << "' as change " << g + 1 << "; events:\n"
                    << t.events_text;
      return;
    }
  }
  EXPECT_EQ(g, got.size()) << "more state changes than expected; events:\n" << t.events_text;
}

void expect_in(double v, double lo, double hi, const std::string& what, const Trial& t) {
  EXPECT_GE(v, lo - kTol) << what << "; events:\n" << t.events_text;
  EXPECT_LE(v, hi + kTol) << what << "; events:\n" << t.events_text;
}

/// The log's rows as the base saw them: the last row of each world time (ticks run back to
/// back after a stall or a clock jump all reach the base at once; the last one counts).
std::vector<std::size_t> base_rows(const Csv& log) {
  const std::vector<double> tw = log.column("t_world_s");
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < tw.size(); ++i) {
    if (i + 1 < tw.size() && tw[i + 1] == tw[i]) continue;
    out.push_back(i);
  }
  return out;
}

double cmd_speed(const Csv& log, std::size_t i) {
  return std::hypot(log.num(i, "cmd_vx_mps"), log.num(i, "cmd_vy_mps"));
}

/// The body speed the STATUS wheel speeds of row i describe (eq. 12's least-squares inverse).
double measured_speed(const Csv& log, std::size_t i, const MecanumKinematics& ik) {
  WheelSpeeds w{};
  for (std::size_t k = 0; k < 4; ++k)
    w[k] = log.num(i, "meas_w" + std::to_string(k + 1) + "_radps");
  const BodyTwist b = ik.forward(w);
  return std::hypot(b.vx_mps, b.vy_mps);
}

bool enabled_state(const std::string& s) {
  return s != "fault" && s != "estop";
}

/// The checks every row shares (see the file's comment).
void common_checks(const Trial& t, int expected_status, int faulted_wheel) {
  ASSERT_EQ(t.run.status, expected_status) << t.run.err;
  ASSERT_FALSE(t.log.rows.empty()) << "no log.csv: " << t.run.err;
  const Config& cfg = t.cfg;
  const double dt = cfg.dt_s();
  const MecanumKinematics ik(cfg.base);
  const std::vector<double> tw = t.log.column("t_world_s");
  const std::vector<std::string> state = t.log.text_column("safety_state");

  // No NaN in any command; the speed within its limit (1e-6: the log's %.9g).
  for (std::size_t i = 0; i < t.log.rows.size(); ++i) {
    for (const char* c : {"cmd_vx_mps", "cmd_vy_mps", "cmd_wz_radps", "cmd_w1_radps",
                          "cmd_w2_radps", "cmd_w3_radps", "cmd_w4_radps"})
      ASSERT_TRUE(std::isfinite(t.log.num(i, c))) << c << " at t_world = " << tw[i];
    ASSERT_TRUE(std::isfinite(tw[i]));
    EXPECT_LE(cmd_speed(t.log, i), cfg.limits.max_speed_mps + 1e-6) << "t_world = " << tw[i];
  }

  // Ticks at which something happened (any event, self-transitions too): the limiter may have
  // restarted there from the measured motion.
  auto event_at = [&](std::size_t i) {
    const double ts = t.log.num(i, "t_s");
    for (const Event& e : t.events)
      if (std::abs(e.t_s - ts) < 0.5 * dt) return true;
    return i > 0 && state[i] != state[i - 1];
  };

  // The acceleration of the enabled commands over the world's time, as the base executes
  // them: a step within max_accel x dt of the previous command, or, at a tick that restarts
  // the limiter, of the measured speed (a ramp from what the wheels do). 1e-4 m/s^2 of
  // rounding: the log's %.9g resolves t_s to 1e-7 s beyond 10 s (1.2e-5 of a tick).
  const std::vector<std::size_t> rows = base_rows(t.log);
  double worst = 0.0, t_worst = 0.0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const std::size_t i = rows[k], p = rows[k - 1];
    if (!enabled_state(state[i])) continue;
    // The world's time is the tick's rounded down to the simulated base's 2 ms steps: two
    // ticks 8.33 ms apart are 8 or 10 ms apart in it. The tick's own time bounds that
    // rounding (it differs from the world's only by a clock jump's offset or a stall).
    const double dtw = tw[i] - tw[p];
    ASSERT_GT(dtw, 0.0);
    const double dth = t.log.num(i, "t_s") - t.log.num(p, "t_s");
    const double dt_eff = std::max(dtw, std::min(dth, dtw + 0.002));
    const double v = cmd_speed(t.log, i);
    double step = std::hypot(t.log.num(i, "cmd_vx_mps") - t.log.num(p, "cmd_vx_mps"),
                             t.log.num(i, "cmd_vy_mps") - t.log.num(p, "cmd_vy_mps"));
    if (!enabled_state(state[p])) step = v;  // after a cut the wheels were braked to rest
    bool restart = false;
    for (std::size_t j = p + 1; j <= i; ++j) restart = restart || event_at(j);
    if (restart) step = std::min(step, std::abs(v - measured_speed(t.log, i, ik)));
    const double a = step / dt_eff;
    if (a > worst) {
      worst = a;
      t_worst = tw[i];
    }
  }
  EXPECT_LE(worst, cfg.limits.max_accel_mps2 + 1e-4)
      << "commanded acceleration over world time at t_world = " << t_worst << "; events:\n"
      << t.events_text;

  // Cut while in fault; no motion commanded while stopped.
  for (std::size_t i = 0; i < t.log.rows.size(); ++i) {
    if (state[i] == "fault") {
      for (const char* c : {"cmd_w1_radps", "cmd_w2_radps", "cmd_w3_radps", "cmd_w4_radps"})
        ASSERT_EQ(t.log.num(i, c), 0.0) << "wheels not cut in fault at t_world = " << tw[i];
    }
    // Stopped: nothing that starts a motion. Entering it from a cut the limiter restarts from
    // the measured speed and ramps down from there (the wheels may still turn); from then on
    // the commanded speed never rises.
    if (state[i] == "stopped" && i > 0) {
      const double v = cmd_speed(t.log, i);
      const double from = state[i - 1] == "stopped"
                              ? cmd_speed(t.log, i - 1)
                              : std::max(cmd_speed(t.log, i - 1), measured_speed(t.log, i, ik));
      EXPECT_LE(v, from + 1e-9) << "motion commanded while stopped at t_world = " << tw[i];
    }
  }

  // In fault for longer than the brake takes, the robot is truly at rest: the firmware cuts
  // at once (motor fault) or, without commands, its watchdog trips after command_timeout_ms
  // and ramps the wheels down at watchdog_decel_radps2 (1.02 m/s = 13.4 rad/s of wheel: 34 ms
  // at 400 rad/s^2). From 0.3 s into the fault: 100 ms + 34 ms + the plant's lag, with margin;
  // the speed over the last 0.1 s of world time under 3 cm/s. With a motor fault the faulted
  // wheel has no current and the simulator's kinematic robot (eq. 12's forward kinematics of
  // the four wheel speeds) rolls with it as the user pulls the handle, so there the three sound
  // wheels are checked: held at rest by the firmware (|w| < 0.3 rad/s = 2.3 cm/s).
  const std::vector<double> rx = t.log.column("robot_world_x_m");
  const std::vector<double> ry = t.log.column("robot_world_y_m");
  std::size_t fault_start = 0;
  for (std::size_t i = 0; i < t.log.rows.size(); ++i) {
    if (state[i] != "fault") continue;
    if (i == 0 || state[i - 1] != "fault") fault_start = i;
    if (tw[i] - tw[fault_start] < 0.3) continue;
    if (faulted_wheel >= 0) {
      for (int w = 0; w < 4; ++w) {
        if (w == faulted_wheel) continue;
        const double m = t.log.num(i, "meas_w" + std::to_string(w + 1) + "_radps");
        ASSERT_LT(std::abs(m), 0.3) << "wheel " << w << " turns while cut at " << tw[i];
      }
      continue;
    }
    std::size_t j = i;
    while (j > 0 && tw[i] - tw[j] < 0.1) --j;
    const double v = std::hypot(rx[i] - rx[j], ry[i] - ry[j]) / (tw[i] - tw[j]);
    ASSERT_LT(v, 0.03) << "the robot moves while cut, at t_world = " << tw[i];
  }

  // Resuming after a stop: within safety.resume_window_s, the commanded speed stays within the
  // person's speed plus safety.catchup_margin_mps (the cap acts on the estimated speed, which
  // just after a reacquire errs by up to 0.15 m/s, measured: 0.2 m/s of tolerance). The
  // person's speed: the fastest 0.5 s of the trial. (Without the cap: 1.99 m/s, issue 13.)
  const std::vector<double> px = t.log.column("person_world_x_m");
  const std::vector<double> py = t.log.column("person_world_y_m");
  double v_person = 0.0;
  for (std::size_t i = 0, j = 0; i < t.log.rows.size(); ++i) {
    while (tw[i] - tw[j] > 0.5) ++j;
    if (tw[i] - tw[j] > 0.45)
      v_person = std::max(v_person, std::hypot(px[i] - px[j], py[i] - py[j]) / (tw[i] - tw[j]));
  }
  for (const Event& e : t.events) {
    if (e.to != "following" || (e.from != "stopped" && e.from != "stopping")) continue;
    if (e.t_s < kFaultT) continue;
    const double bound = v_person + cfg.safety.catchup_margin_mps + 0.2;
    for (std::size_t i = 0; i < t.log.rows.size(); ++i) {
      const double ts = t.log.num(i, "t_s");
      if (ts < e.t_s - kTol || ts > e.t_s + cfg.safety.resume_window_s) continue;
      EXPECT_LE(cmd_speed(t.log, i), bound)
          << "catch-up beyond the person's " << v_person << " m/s + margin at t = " << ts;
    }
  }
}

/// Following at the fault's start (the row tests a fault while following).
void expect_following_at_fault(const Trial& t) {
  const std::vector<double> tw = t.log.column("t_world_s");
  for (std::size_t i = 0; i < tw.size(); ++i) {
    if (tw[i] >= kFaultT - 0.05) {
      EXPECT_EQ(t.log.cell(i, "safety_state"), "following") << "at t_world = " << tw[i];
      EXPECT_GT(cmd_speed(t.log, i), 0.5) << "not at walking speed at the fault";
      return;
    }
  }
  ADD_FAILURE() << "the trial ended before the fault";
}

/// After a fault cleared at t_clear_s: following again, but only after a steady run of
/// reacquire_s that began after it, and with no motion before (checked by common_checks).
void expect_steady_resume(const Trial& t, double t_clear_s, double t_latest_s) {
  const auto back = first_change_to(t, "following", kFaultT);
  ASSERT_TRUE(back.has_value()) << "never followed again; events:\n" << t.events_text;
  EXPECT_EQ(back->cause, "person reacquired");
  expect_in(back->t_s, t_clear_s + t.cfg.safety.reacquire_s - t.cfg.dt_s(), t_latest_s,
            "following again only after a steady reacquire once the fault has cleared", t);
}

/// The first enabled command after the tick of `e` ramps from the measured speed: within
/// max_accel x dt of it (the limiter resynced, spec: "followed by a ramp from the measured
/// speed").
void expect_ramp_from_measured(const Trial& t, const Event& e) {
  const MecanumKinematics ik(t.cfg.base);
  for (std::size_t i = 0; i < t.log.rows.size(); ++i) {
    if (t.log.num(i, "t_s") < e.t_s - kTol) continue;
    if (!enabled_state(t.log.cell(i, "safety_state"))) continue;
    const double v = cmd_speed(t.log, i);
    const double m = measured_speed(t.log, i, ik);
    EXPECT_LE(std::abs(v - m), t.cfg.limits.max_accel_mps2 * t.cfg.dt_s() + 1e-6)
        << "the command at t = " << t.log.num(i, "t_s") << " (" << v
        << " m/s) does not ramp from the measured " << m << " m/s after '" << e.cause << "'";
    return;
  }
}

// ---------------------------------------------------------------------------------------------
// The rows.

struct Row {
  const char* name;
  const char* events;  // YAML lines of the fault's events
  double duration_s;
  int exit_status;
  std::function<void(const Trial&, const Timing&)> check;
  int faulted_wheel = -1;  // a motor_fault's wheel (the robot-at-rest check differs)
};

// Lost: the last detections were captured before T and delivered within the camera latency
// (<= 24.5 ms) and one tick; the stop starts lost_timeout_s (0.5 s) after the tick that saw
// them: in [T + 0.5 - dt, T + 0.0245 + dt + 0.5]. Then stopping (at rest) and, the cameras
// back at T + 1, following after a steady reacquire: >= T + 1 + reacquire_s - dt. The person
// stands from ~9.8 s with the far leg behind the near one at times, so both legs may only be
// seen once they walk on at 13 s: the latest 14.5 s.
void check_person_lost(const Trial& t, const Timing& k, double t_clear_s) {
  expect_following_at_fault(t);
  expect_states(t, kFaultT, {"stopping", "stopped?", "following"});
  const auto lost = first_change_to(t, "stopping", kFaultT);
  ASSERT_TRUE(lost.has_value()) << t.events_text;
  EXPECT_EQ(lost->cause, "person lost");
  const double to = t.cfg.safety.lost_timeout_s;
  expect_in(lost->t_s, kFaultT + to - k.dt_s, kFaultT + k.latency_max_s + k.dt_s + to,
            "person lost after lost_timeout_s", t);
  expect_steady_resume(t, t_clear_s, 14.5);
}

// Link down (stall, heavy corruption): the last STATUS arrived in the 4 ms before T; the fault
// comes at the first tick more than link_timeout_s (0.1 s) after it: in
// (T - 0.004 + 0.1, T + 0.1 + dt]. It clears at the first tick after a STATUS is back: in
// [T_clear, T_clear + 0.004 + dt]. Then stopped, and following after a steady reacquire.
void check_link_down(const Trial& t, const Timing& k, double t_clear_s) {
  expect_following_at_fault(t);
  expect_states(t, kFaultT, {"fault", "stopped", "following"});
  const auto fault = first_change_to(t, "fault", kFaultT);
  ASSERT_TRUE(fault.has_value()) << t.events_text;
  EXPECT_EQ(fault->cause, "link lost");
  const double lt = t.cfg.safety.link_timeout_s;
  expect_in(fault->t_s, kFaultT - k.status_period_s + lt, kFaultT + lt + k.dt_s,
            "fault within link_timeout_s + 1 tick of the link going down", t);
  const auto cleared = first_change_to(t, "stopped", fault->t_s);
  ASSERT_TRUE(cleared.has_value()) << t.events_text;
  EXPECT_EQ(cleared->cause, "fault cleared");
  expect_in(cleared->t_s, t_clear_s, t_clear_s + k.status_period_s + k.dt_s,
            "fault cleared at the first tick after the link is back", t);
  expect_steady_resume(t, cleared->t_s, 14.5);
}

const std::vector<Row>& rows() {
  static const std::vector<Row> r = {
      // Camera lost: all four cameras deliver nothing for 1 s.
      {"camera_lost",
       "  - {type: camera_fail, t_s: 8.0, duration_s: 1.0, camera: 0}\n"
       "  - {type: camera_fail, t_s: 8.0, duration_s: 1.0, camera: 1}\n"
       "  - {type: camera_fail, t_s: 8.0, duration_s: 1.0, camera: 2}\n"
       "  - {type: camera_fail, t_s: 8.0, duration_s: 1.0, camera: 3}\n",
       16.0, 0, [](const Trial& t, const Timing& k) { check_person_lost(t, k, kFaultT + 1.0); }},
      // Camera frozen: all four repeat their last frame (its old capture time, its old
      // detections) for 1 s. A repeated frame is no new sighting: the same as lost.
      {"camera_frozen",
       "  - {type: camera_freeze, t_s: 8.0, duration_s: 1.0, camera: 0}\n"
       "  - {type: camera_freeze, t_s: 8.0, duration_s: 1.0, camera: 1}\n"
       "  - {type: camera_freeze, t_s: 8.0, duration_s: 1.0, camera: 2}\n"
       "  - {type: camera_freeze, t_s: 8.0, duration_s: 1.0, camera: 3}\n",
       16.0, 0, [](const Trial& t, const Timing& k) { check_person_lost(t, k, kFaultT + 1.0); }},
      // One tag hidden for 2 s (t0 of the left calf; t1 and the right calf's stay in view):
      // the fusion carries on with the others, no state change at all.
      {"tag_hidden", "  - {type: hide_tags, t_s: 8.0, duration_s: 2.0, ids: [0]}\n", 12.0, 0,
       [](const Trial& t, const Timing&) {
         expect_following_at_fault(t);
         expect_states(t, kFaultT, {});
       }},
      // Link stalled for 0.5 s: no byte either way.
      {"link_stall", "  - {type: link_stall, t_s: 8.0, duration_s: 0.5}\n", 16.0, 0,
       [](const Trial& t, const Timing& k) { check_link_down(t, k, kFaultT + 0.5); }},
      // Link corrupted heavily for 0.5 s: a bit flipped in 30 % of the bytes, so no frame of
      // 20-30 bytes survives (0.7^20 = 8e-4): down as a stall, and each end counted the
      // damaged frames (none moved a wheel: the commands stay within limits).
      {"link_corrupt_heavy", "  - {type: link_corrupt, t_s: 8.0, duration_s: 0.5, rate: 0.3}\n",
       16.0, 0,
       [](const Trial& t, const Timing& k) {
         check_link_down(t, k, kFaultT + 0.5);
         EXPECT_GT(t.summary["link"]["mcu_rx_errors"].number, 10.0);
         EXPECT_GT(t.summary["link"]["host_rx_errors"].number, 10.0);
       }},
      // Link corrupted lightly for 3 s: 0.5 % of the bytes (a STATUS survives with p ~ 0.9;
      // one in 100 ms is all the link timeout needs): no state change, the errors counted.
      {"link_corrupt_light", "  - {type: link_corrupt, t_s: 8.0, duration_s: 3.0, rate: 0.005}\n",
       12.0, 0,
       [](const Trial& t, const Timing&) {
         expect_following_at_fault(t);
         expect_states(t, kFaultT, {});
         EXPECT_GT(t.summary["link"]["mcu_rx_errors"].number, 0.0);
         EXPECT_GT(t.summary["link"]["host_rx_errors"].number, 0.0);
       }},
      // Link lost for good at T (stalled past the end of the 12 s trial): in fault to the end,
      // the wheels cut and the robot at rest (common checks); not back within
      // safety.link_giveup_s (2 s), the run ends in error (exit 1, issue 13: "a link lost
      // mid-run and not back within a documented time ends the run with exit 1 and one line
      // saying what was lost and when"; docs/link.md).
      {"link_lost", "  - {type: link_stall, t_s: 8.0, duration_s: 100.0}\n", 12.0, 1,
       [](const Trial& t, const Timing& k) {
         expect_following_at_fault(t);
         expect_states(t, kFaultT, {"fault"});
         const auto fault = first_change_to(t, "fault", kFaultT);
         ASSERT_TRUE(fault.has_value()) << t.events_text;
         expect_in(fault->t_s, kFaultT - k.status_period_s + t.cfg.safety.link_timeout_s,
                   kFaultT + t.cfg.safety.link_timeout_s + k.dt_s, "fault on the lost link", t);
         EXPECT_EQ(nonempty_lines(t.run.err).size(), 1u) << t.run.err;
         EXPECT_NE(t.run.err.find("link"), std::string::npos) << t.run.err;
         // The run ends safety.link_giveup_s after the loss was seen (within a tick).
         const double t_end = t.log.num(t.log.rows.size() - 1, "t_s");
         expect_in(t_end, fault->t_s + t.cfg.safety.link_giveup_s,
                   fault->t_s + t.cfg.safety.link_giveup_s + k.dt_s,
                   "the run ends link_giveup_s after the link was lost", t);
       }},
      // Microcontroller reset (held 50 ms, then booted afresh: watchdog tripped, no command):
      // less than link_timeout_s without STATUS, so no link fault; its first STATUS carries the
      // watchdog flag: the loop sees the trip at the next tick, in
      // [T + 0.05, T + 0.05 + 0.004 + dt], stops, and ramps from the measured speed; following
      // again after a steady reacquire from then.
      {"mcu_reset", "  - {type: mcu_reset, t_s: 8.0, duration_s: 0.05}\n", 16.0, 0,
       [](const Trial& t, const Timing& k) {
         expect_following_at_fault(t);
         expect_states(t, kFaultT, {"stopping", "stopped?", "following"});
         const auto trip = first_change_to(t, "stopping", kFaultT);
         ASSERT_TRUE(trip.has_value()) << t.events_text;
         EXPECT_NE(trip->cause.find("watchdog"), std::string::npos) << trip->cause;
         expect_in(trip->t_s, kFaultT + 0.05, kFaultT + 0.05 + k.status_period_s + k.dt_s,
                   "the watchdog trip of the rebooted MCU seen at its first STATUS", t);
         expect_ramp_from_measured(t, *trip);
         expect_steady_resume(t, trip->t_s, 14.5);
       }},
      // Motor fault on wheel 2 for 0.5 s: the STATUS flag within 4 ms, the fault at the next
      // tick: [T, T + 0.004 + dt]; cleared at the first tick after it: [T + 0.5, T + 0.5 +
      // 0.004 + dt]; then as after a lost link.
      {"motor_fault", "  - {type: motor_fault, t_s: 8.0, duration_s: 0.5, wheel: 2}\n", 16.0, 0,
       [](const Trial& t, const Timing& k) {
         expect_following_at_fault(t);
         expect_states(t, kFaultT, {"fault", "stopped", "following"});
         const auto fault = first_change_to(t, "fault", kFaultT);
         ASSERT_TRUE(fault.has_value()) << t.events_text;
         EXPECT_EQ(fault->cause, "motor fault");
         expect_in(fault->t_s, kFaultT, kFaultT + k.status_period_s + k.dt_s,
                   "fault at the first STATUS with the motor fault", t);
         const auto cleared = first_change_to(t, "stopped", fault->t_s);
         ASSERT_TRUE(cleared.has_value()) << t.events_text;
         EXPECT_EQ(cleared->cause, "fault cleared");
         expect_in(cleared->t_s, kFaultT + 0.5, kFaultT + 0.5 + k.status_period_s + k.dt_s,
                   "fault cleared at the first STATUS without it", t);
         expect_steady_resume(t, cleared->t_s, 14.5);
       },
       2},
      // The loop starved of CPU: the tick due at T is delivered 0.3 s late (the world runs on;
      // the MCU's watchdog trips after command_timeout_ms = 100 ms and ramps the wheels down).
      // The late tick is seen as such at once, at world time T + 0.3 (+ less than a tick of
      // the schedule's phase): "loop stall", a stop, a ramp from the measured speed; following
      // again after a steady reacquire from then.
      {"loop_stall", "  - {type: loop_stall, t_s: 8.0, duration_s: 0.3}\n", 16.0, 0,
       [](const Trial& t, const Timing& k) {
         expect_following_at_fault(t);
         expect_states(t, kFaultT, {"stopping", "stopped?", "following"});
         const auto stall = first_change_to(t, "stopping", kFaultT);
         ASSERT_TRUE(stall.has_value()) << t.events_text;
         EXPECT_EQ(stall->cause, "loop stall");
         expect_in(stall->t_s, kFaultT + 0.3, kFaultT + 0.3 + k.dt_s,
                   "the stall seen at the late tick", t);
         expect_ramp_from_measured(t, *stall);
         expect_steady_resume(t, stall->t_s, 14.5);
       }},
      // The host clock jumps 1 s forward at T (the world does not): to the loop a tick 1 s
      // late and a STATUS 1 s old. Either a fault (link) or a stop (stall) at the first tick
      // after the jump, host time in [T + 1, T + 1 + dt]; no commanded step over the world's
      // time (common checks); following again after a steady reacquire.
      {"clock_jump", "  - {type: clock_jump, t_s: 8.0, dt_s: 1.0}\n", 17.0, 0,
       [](const Trial& t, const Timing& k) {
         expect_following_at_fault(t);
         const std::vector<Event> changes = changes_from(t, kFaultT);
         ASSERT_FALSE(changes.empty()) << "the jump went unseen; events:\n" << t.events_text;
         EXPECT_TRUE(changes[0].to == "fault" || changes[0].to == "stopping") << t.events_text;
         expect_in(changes[0].t_s, kFaultT + 1.0, kFaultT + 1.0 + k.dt_s,
                   "the jump seen at the first tick after it", t);
         // Host time is world time + 1 s from here: the person stands until 14 s host time.
         const auto back = first_change_to(t, "following", kFaultT);
         ASSERT_TRUE(back.has_value()) << "never followed again; events:\n" << t.events_text;
         EXPECT_GE(back->t_s, changes[0].t_s + t.cfg.safety.reacquire_s - k.dt_s - kTol)
             << t.events_text;
         EXPECT_LE(back->t_s, 15.5 + kTol) << t.events_text;
       }},
  };
  return r;
}

class FaultMatrix : public ::testing::TestWithParam<std::size_t> {};

TEST_P(FaultMatrix, ReachesItsSafeStateInTimeAndResumesSafely) {
  const Row& row = rows()[GetParam()];
  const Trial t = run_row(row.name, row.events, row.duration_s);
  common_checks(t, row.exit_status, row.faulted_wheel);
  if (HasFatalFailure()) return;
  row.check(t, Timing{});
}

INSTANTIATE_TEST_SUITE_P(Rows, FaultMatrix, ::testing::Range<std::size_t>(0, rows().size()),
                         [](const ::testing::TestParamInfo<std::size_t>& p) {
                           return std::string(rows()[p.param].name);
                         });

// The fault events are refused with the serial base, which cannot inject them (exit 2, one
// line naming the option and the event).
TEST(FaultEvents, NeedTheSimulatedBase) {
  const fs::path dir = fresh_dir("fault_serial");
  write_text(dir / "scenario.yaml",
             scenario_text("serial", "  - {type: link_stall, t_s: 8.0, duration_s: 0.5}\n"));
  const RunResult r = run_canefollow(
      "sim --scenario scenario.yaml --base serial:/dev/null --quiet --no-figures --out trial", dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(nonempty_lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("link_stall"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace canefollow::e2e
