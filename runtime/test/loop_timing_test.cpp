// The loop's timing (run_following): ticks run at the time the clock really reads after the
// sleep, a tick late by more than a period is an overrun that drops the missed ticks, and a
// tick later than the MCU's command timeout is a loop stall the supervisor acts on. A fake
// clock whose sleep_until returns late on chosen ticks, a fake microcontroller with the
// protocol's watchdog, and a user seen by every camera at a fixed place ahead of the robot.
// Also: the operator's e-stop and reset flags, and the odometry under a lost link.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <map>
#include <string>
#include <vector>

#include "canefollow/runtime/following_loop.hpp"
#include "synthetic_tags.hpp"

namespace canefollow {
namespace {

/// Simulated time that oversleeps: the n-th sleep_until (0-based) returns late_s[n] late.
class LateClock final : public Clock {
 public:
  explicit LateClock(std::map<int, double> late_s) : late_s_(std::move(late_s)) {}
  double now_s() const override { return t_s_; }
  void sleep_until(double t_s) override {
    const auto it = late_s_.find(sleeps_++);
    const double wake_s = t_s + (it != late_s_.end() ? it->second : 0.0);
    if (wake_s > t_s_) t_s_ = wake_s;
  }
  void advance(double dt_s) { t_s_ += dt_s; }  // time spent within a tick

 private:
  std::map<int, double> late_s_;
  int sleeps_ = 0;
  double t_s_ = 0.0;
};

/// The user's calves at a fixed place in the body frame, every camera's view of every tag,
/// captured 20 ms before the tick.
class FixedUser final : public CameraSource {
 public:
  FixedUser(const Config& cfg, double x_m) {
    add(cfg, Leg::kLeft, pose_from_xyz_rpy(Vec3(x_m + 0.05, 0.55, 0.30), Vec3::Zero()));
    add(cfg, Leg::kRight, pose_from_xyz_rpy(Vec3(x_m - 0.05, 0.35, 0.30), Vec3::Zero()));
  }
  bool read(double t_s, std::vector<CameraFrame>& frames) override {
    frames = frames_;
    for (CameraFrame& f : frames) f.t_capture_s = t_s - 0.02;
    return true;
  }

 private:
  void add(const Config& cfg, Leg leg, const Pose3& X_body_leg) {
    for (const TagDetection& d : test::synthetic_leg_detections(cfg, leg, X_body_leg)) {
      CameraFrame* frame = nullptr;
      for (CameraFrame& f : frames_) {
        if (f.camera == d.camera) frame = &f;
      }
      if (frame == nullptr) {
        frames_.push_back(CameraFrame{d.camera, 0.0, false, {}, {}});
        frame = &frames_.back();
      }
      frame->detections.push_back(d);
    }
  }
  std::vector<CameraFrame> frames_;
};

/// A microcontroller as protocol.md has it: the wheels follow an enabled command at once;
/// without a command for timeout_ms the watchdog trips (flag set, wheels at rest: the ramp
/// is over by the time the stalled host looks) until an enabled command arrives.
class FakeMcu final : public BaseBackend {
 public:
  void write(double t_s, const WheelCommand& cmd) override {
    t_last_cmd_s_ = t_s;
    timeout_s_ = cmd.timeout_ms * 1e-3;
    if (cmd.enable) tripped_ = false;
    w_radps_ = cmd.enable && !cmd.estop ? cmd.w_radps : std::array<double, 4>{};
    ++writes_;
  }
  BaseStatus read(double t_s) override {
    if (writes_ > 0 && t_s - t_last_cmd_s_ >= timeout_s_) {
      tripped_ = true;
      w_radps_ = {};
    }
    BaseStatus s;
    s.valid = true;
    s.link_ok = true;
    s.t_received_s = t_s;
    s.w_meas_radps = w_radps_;
    s.watchdog_tripped = tripped_ || writes_ == 0;
    return s;
  }

 private:
  double t_last_cmd_s_ = 0.0;
  double timeout_s_ = 0.1;
  bool tripped_ = false;
  long writes_ = 0;
  std::array<double, 4> w_radps_{};
};

struct Seen {
  double t_s;
  double late_s;
  double vx_mps;
  bool has_event;
  std::string cause;
  std::string state;
  LoopStats loop;
};

class Recorder final : public TickObserver {
 public:
  void on_tick(const TickRecord& r) override {
    const TickCommand& c = *r.command;
    ticks.push_back({r.t_s, r.late_s, c.cmd_body.vx_mps, c.has_event,
                     c.has_event ? c.event.cause : "", to_string(c.state), r.loop});
  }
  std::vector<Seen> ticks;
};

// Ticks 0-719 (6 s at 120 Hz) with the user 0.3 m further ahead than the target (0.35 m):
// the robot follows forward. Sleep 300 returns half a period late (late, not an overrun),
// sleep 400 2.5 periods late (an overrun, 20.8 ms: no stall), sleep 500 0.255 s late (an
// overrun and a stall: 0.255 s > the 100 ms command timeout; not a whole number of periods,
// so the next boundary is unambiguous).
TEST(LoopTiming, LateTicksRunAtTheRealTimeOverrunsDropTicksAndAStallStopsTheRobot) {
  const Config cfg = default_config();
  const double dt = cfg.dt_s();
  FollowingLoop loop(cfg);
  LateClock clock({{300, 0.5 * dt}, {400, 2.5 * dt}, {500, 0.255}});
  FixedUser cameras(cfg, 0.65);
  FakeMcu base;
  Recorder rec;
  RunLimits limits;
  limits.duration_s = 6.0;
  run_following(clock, cameras, base, loop, rec, limits);
  ASSERT_GT(rec.ticks.size(), 500u);

  // Ticks 300 and 400 (the sleeps and the ticks are one to one until the first overrun).
  EXPECT_NEAR(rec.ticks[300].t_s, 300 * dt + 0.5 * dt, 1e-9);
  EXPECT_NEAR(rec.ticks[300].late_s, 0.5 * dt, 1e-9);
  EXPECT_NEAR(rec.ticks[301].t_s, 301 * dt, 1e-9);  // back on the schedule
  EXPECT_NEAR(rec.ticks[400].t_s, 402.5 * dt, 1e-9);
  // The overrun drops the missed slots 401 and 402: the next tick is at the boundary of slot
  // 403, not a burst of catch-up ticks.
  EXPECT_NEAR(rec.ticks[401].t_s, 403 * dt, 1e-9);
  EXPECT_NEAR(rec.ticks[401].late_s, 0.0, 1e-12);
  EXPECT_EQ(rec.ticks[400].loop.overruns, 1);
  EXPECT_EQ(rec.ticks[400].loop.stalls, 0);
  // No burst anywhere: the closest two ticks are the late ones and the boundary after them
  // (0.5 periods after tick 300 and 400, 0.4 after the stall).
  for (std::size_t i = 1; i < rec.ticks.size(); ++i) {
    EXPECT_GT(rec.ticks[i].t_s - rec.ticks[i - 1].t_s, 0.39 * dt) << "tick " << i;
  }

  // The stall: tick 500 runs 0.255 s late, at slot 502 + 0.255 / dt = 532.6; the next one
  // at slot 533.
  const Seen& stall = rec.ticks[500];
  EXPECT_NEAR(stall.t_s, 502 * dt + 0.255, 1e-9);
  EXPECT_EQ(stall.loop.overruns, 2);
  EXPECT_EQ(stall.loop.stalls, 1);
  EXPECT_NEAR(stall.loop.max_late_s, 0.255, 1e-9);
  EXPECT_NEAR(rec.ticks[501].t_s, 533 * dt, 1e-9);
  ASSERT_TRUE(stall.has_event);
  EXPECT_EQ(stall.cause, "loop stall");
  EXPECT_EQ(stall.state, "stopping");
  // Following at speed before the stall; the fake MCU's watchdog stopped the wheels during it,
  // so the first command after the stall starts from rest (a ramp), not from the pre-stall
  // speed.
  EXPECT_GT(rec.ticks[499].vx_mps, 0.3);
  EXPECT_EQ(rec.ticks[499].state, "following");
  EXPECT_LE(std::abs(stall.vx_mps), cfg.limits.max_accel_mps2 * 0.1 + 1e-9);
  // Following again after a steady reacquire of reacquire_s from the tick after the stall.
  double t_follow_s = -1.0;
  for (std::size_t i = 501; i < rec.ticks.size() && t_follow_s < 0.0; ++i) {
    if (rec.ticks[i].state == "following") t_follow_s = rec.ticks[i].t_s;
  }
  ASSERT_GT(t_follow_s, 0.0);
  EXPECT_GE(t_follow_s, rec.ticks[501].t_s + cfg.safety.reacquire_s - 1e-9);
  const LoopStats& end = rec.ticks.back().loop;
  EXPECT_EQ(end.ticks, static_cast<long>(rec.ticks.size()));
  EXPECT_EQ(end.overruns, 2);
  EXPECT_EQ(end.stalls, 1);
}

// A clock that is never late (the simulator's): every tick at its scheduled time, nothing
// counted.
TEST(LoopTiming, AnOnTimeClockRunsEveryTickOnTheSchedule) {
  const Config cfg = default_config();
  const double dt = cfg.dt_s();
  FollowingLoop loop(cfg);
  LateClock clock({});
  FixedUser cameras(cfg, 0.35);
  FakeMcu base;
  Recorder rec;
  RunLimits limits;
  limits.duration_s = 2.0;
  run_following(clock, cameras, base, loop, rec, limits);
  ASSERT_EQ(rec.ticks.size(), 241u);  // t = 0 .. 2 s inclusive
  for (std::size_t i = 0; i < rec.ticks.size(); ++i) {
    EXPECT_EQ(rec.ticks[i].t_s, static_cast<double>(i) * dt);
    EXPECT_EQ(rec.ticks[i].late_s, 0.0);
  }
  const LoopStats& end = rec.ticks.back().loop;
  EXPECT_EQ(end.overruns, 0);
  EXPECT_EQ(end.stalls, 0);
  EXPECT_EQ(end.max_late_s, 0.0);
}

// The operator's flags: the e-stop engaged for 1 s, a reset requested during it (ignored),
// then another after the release; the loop clears the reset request once it has passed it.
class FlagCameras final : public CameraSource {
 public:
  FlagCameras(CameraSource& inner, volatile std::sig_atomic_t& estop,
              volatile std::sig_atomic_t& reset)
      : inner_(inner), estop_(estop), reset_(reset) {}
  bool read(double t_s, std::vector<CameraFrame>& frames) override {
    estop_ = t_s >= 1.0 && t_s < 2.0 ? 1 : 0;
    if (std::abs(t_s - 1.5) < 1e-6 || std::abs(t_s - 3.0) < 1e-6) reset_ = 1;
    return inner_.read(t_s, frames);
  }

 private:
  CameraSource& inner_;
  volatile std::sig_atomic_t& estop_;
  volatile std::sig_atomic_t& reset_;
};

TEST(LoopTiming, TheOperatorsEstopLatchesUntilTheResetFlag) {
  const Config cfg = default_config();
  FollowingLoop loop(cfg);
  LateClock clock({});
  FixedUser user(cfg, 0.35);
  volatile std::sig_atomic_t estop = 0;
  volatile std::sig_atomic_t reset = 0;
  FlagCameras cameras(user, estop, reset);
  FakeMcu base;
  Recorder rec;
  RunLimits limits;
  limits.duration_s = 4.0;
  limits.estop_flag = &estop;
  limits.reset_flag = &reset;
  run_following(clock, cameras, base, loop, rec, limits);
  std::vector<std::string> causes;
  for (const Seen& s : rec.ticks) {
    if (s.has_event) causes.push_back(s.cause);
    if (s.t_s >= 1.0 && s.t_s < 3.0) {
      EXPECT_EQ(s.state, "estop") << s.t_s;
    }
  }
  EXPECT_EQ(reset, 0);  // passed to the tick at 3.0 s and cleared
  const std::vector<std::string> expected{"person acquired",
                                          "operator e-stop",
                                          "reset ignored (e-stop engaged)",
                                          "e-stop released (awaiting reset)",
                                          "e-stop reset",
                                          "person reacquired"};
  EXPECT_EQ(causes, expected);
}

// A lost link's STATUS is stale: its wheel speeds are those before the silence, while the
// MCU's watchdog brakes the wheels. The odometry (and the person's track in the odom frame)
// must not drive on by them; it did, at the last speed, for the whole of a link stall.
TEST(LoopOdometry, AStaleStatusOfALostLinkDoesNotMoveTheOdometry) {
  const Config cfg = default_config();
  const MecanumKinematics kin(cfg.base);
  const WheelSpeeds w = kin.inverse(BodyTwist{1.0, 0.0, 0.0});
  for (const bool link_ok : {true, false}) {
    FollowingLoop loop(cfg);
    BaseStatus st;
    st.valid = true;
    st.link_ok = link_ok;
    for (std::size_t i = 0; i < 4; ++i) st.w_meas_radps[i] = w[i];
    const std::vector<CameraFrame> none;
    double x_m = 0.0;
    for (int k = 0; k <= 60; ++k) x_m = loop.tick(k * cfg.dt_s(), none, st).X_odom_body.x;
    // 0.5 s at 1 m/s with a live link; nothing without one.
    EXPECT_NEAR(x_m, link_ok ? 0.5 : 0.0, 0.01) << "link_ok " << link_ok;
  }
}

// A base whose n-th write moves the clock on by write_s[n] (a write blocked on a full serial
// buffer): time otherwise stands still within a tick, as the simulator's.
class SlowWriteBase final : public BaseBackend {
 public:
  SlowWriteBase(LateClock& clock, std::map<int, double> write_s)
      : clock_(clock), write_s_(std::move(write_s)) {}
  void write(double t_s, const WheelCommand& cmd) override {
    const auto it = write_s_.find(writes_++);
    if (it != write_s_.end()) clock_.advance(it->second);
    mcu_.write(t_s, cmd);
  }
  BaseStatus read(double t_s) override { return mcu_.read(t_s); }

 private:
  LateClock& clock_;
  std::map<int, double> write_s_;
  int writes_ = 0;
  FakeMcu mcu_;
};

/// FixedUser's frames, arrived on the host 5 ms before the tick (captured 20 ms before it).
class ArrivedUser final : public CameraSource {
 public:
  explicit ArrivedUser(const Config& cfg) : user_(cfg, 0.35) {}
  bool read(double t_s, std::vector<CameraFrame>& frames) override {
    user_.read(t_s, frames);
    for (CameraFrame& f : frames) f.t_arrival_s = t_s - 0.005;
    return true;
  }

 private:
  FixedUser user_;
};

class TimingRecorder final : public TickObserver {
 public:
  void on_tick(const TickRecord& r) override {
    timings.push_back(r.timing);
    overrun.push_back(r.overrun);
    loop = r.loop;
  }
  std::vector<TickTiming> timings;
  std::vector<bool> overrun;
  LoopStats loop;
};

// The frames' ages and the deadline on the loop's clock. Frames captured 20 ms and arrived
// 5 ms before each tick: on a tick whose write takes no time, 20 ms from capture and 5 ms from
// arrival to the command. Tick 100 wakes half a period late and its write takes 0.6 periods
// (the command goes out 1.1 periods after the schedule): a deadline miss that is no overrun;
// its frames are 0.6 periods older when the command is written. Tick 200 wakes 2.5 periods
// late: an overrun, and so a deadline miss. The stages' wall times are each >= 0 and, as
// disjoint parts of the tick, add up to no more than its total.
TEST(LoopTiming, FrameAgesAndDeadlinesAreMeasuredOnTheLoopsClock) {
  const Config cfg = default_config();
  const double dt = cfg.dt_s();
  FollowingLoop loop(cfg);
  LateClock clock({{100, 0.5 * dt}, {200, 2.5 * dt}});
  ArrivedUser cameras(cfg);
  SlowWriteBase base(clock, {{100, 0.6 * dt}});
  TimingRecorder rec;
  RunLimits limits;
  limits.duration_s = 2.0;
  run_following(clock, cameras, base, loop, rec, limits);
  ASSERT_GT(rec.timings.size(), 201u);
  const TickTiming& on_time = rec.timings[50];
  EXPECT_NEAR(on_time.capture_to_command_s, 0.020, 1e-9);
  EXPECT_NEAR(on_time.arrival_to_command_s, 0.005, 1e-9);
  EXPECT_FALSE(on_time.deadline_miss);
  const TickTiming& slow = rec.timings[100];
  EXPECT_TRUE(slow.deadline_miss);
  EXPECT_FALSE(rec.overrun[100]);
  EXPECT_NEAR(slow.capture_to_command_s, 0.020 + 0.6 * dt, 1e-9);
  EXPECT_NEAR(slow.arrival_to_command_s, 0.005 + 0.6 * dt, 1e-9);
  EXPECT_TRUE(rec.timings[200].deadline_miss);
  EXPECT_TRUE(rec.overrun[200]);
  EXPECT_EQ(rec.loop.deadline_misses, 2);
  EXPECT_EQ(rec.loop.overruns, 1);
  for (std::size_t i = 0; i < rec.timings.size(); ++i) {
    const TickTiming& t = rec.timings[i];
    const double parts = t.read_s + t.detect_s + t.pose_s + t.fuse_s + t.control_s + t.write_s;
    EXPECT_GE(std::min({t.read_s, t.detect_s, t.pose_s, t.fuse_s, t.control_s, t.write_s}), 0.0);
    EXPECT_LE(parts, t.total_s + 1e-12) << "tick " << i;
  }
}

// A tick without a new frame has no frame age (NaN, left out of summary.json's quantiles).
TEST(LoopTiming, ATickWithoutFramesHasNoFrameAge) {
  const Config cfg = default_config();
  FollowingLoop loop(cfg);
  const TickRecord& r = loop.tick(0.0, {}, BaseStatus{});
  EXPECT_TRUE(std::isnan(loop.finish_tick(0, 0, 0, 0.0, 0.0).timing.capture_to_command_s));
  EXPECT_TRUE(std::isnan(r.timing.arrival_to_command_s));
  EXPECT_FALSE(r.timing.deadline_miss);
}

}  // namespace
}  // namespace canefollow
