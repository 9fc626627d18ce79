// RunLimits::command_source (following_loop.hpp): a source that sends its own wheel command in
// place of the loop's at every tick (the velocity bench), while the loop still ticks and is
// observed; the loop's final braking command is its own; hold_still wins over the source.
#include <gtest/gtest.h>

#include <vector>

#include "canefollow/runtime/following_loop.hpp"

namespace canefollow {
namespace {

/// Simulated time: sleeping jumps to the time asked for.
class StepClock final : public Clock {
 public:
  double now_s() const override { return t_s_; }
  void sleep_until(double t_s) override { t_s_ = t_s > t_s_ ? t_s : t_s_; }

 private:
  double t_s_ = 0.0;
};

/// Cameras that deliver nothing for `ticks` ticks, then end.
class NoFrames final : public CameraSource {
 public:
  explicit NoFrames(int ticks) : left_(ticks) {}
  bool read(double, std::vector<CameraFrame>& frames) override {
    frames.clear();
    return left_-- > 0;
  }

 private:
  int left_;
};

/// A base that keeps every command it is sent.
class RecordingBase final : public BaseBackend {
 public:
  BaseStatus read(double) override { return BaseStatus{}; }
  void write(double, const WheelCommand& cmd) override { sent.push_back(cmd); }
  std::vector<WheelCommand> sent;
};

/// Wheel 1 at 1 + the tick's index rad/s, the others at rest, enabled.
class CountingSource final : public WheelCommandSource {
 public:
  WheelCommand command(double, const TickRecord&) override {
    WheelCommand c;
    c.w_radps = {1.0 + calls++, 0.0, 0.0, 0.0};
    c.enable = true;
    return c;
  }
  int calls = 0;
};

class CountingObserver final : public TickObserver {
 public:
  void on_tick(const TickRecord&) override { ++ticks; }
  int ticks = 0;
};

TEST(CommandSource, ReplacesEveryTicksCommandAndTheLoopBrakesAtTheEnd) {
  const Config cfg = default_config();
  FollowingLoop loop(cfg);
  StepClock clock;
  NoFrames cameras(5);
  RecordingBase base;
  CountingSource source;
  CountingObserver observer;
  RunLimits limits;
  limits.command_source = &source;
  EXPECT_EQ(run_following(clock, cameras, base, loop, observer, limits), 5);
  EXPECT_EQ(observer.ticks, 5);     // the loop ticked and was observed as without a source
  ASSERT_EQ(base.sent.size(), 6u);  // five ticks and the final braking command
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_TRUE(base.sent[k].enable) << k;
    EXPECT_EQ(base.sent[k].w_radps[0], 1.0 + static_cast<double>(k)) << k;
  }
  // Nobody in view: the loop itself would not have enabled the wheels; its last command
  // disables them, whatever the source sent before.
  EXPECT_FALSE(base.sent.back().enable);
  EXPECT_EQ(base.sent.back().w_radps[0], 0.0);
}

TEST(CommandSource, HoldStillWinsOverTheSource) {
  const Config cfg = default_config();
  FollowingLoop loop(cfg);
  StepClock clock;
  NoFrames cameras(3);
  RecordingBase base;
  CountingSource source;
  CountingObserver observer;
  RunLimits limits;
  limits.command_source = &source;
  limits.hold_still = true;
  run_following(clock, cameras, base, loop, observer, limits);
  EXPECT_EQ(source.calls, 0);
  for (const WheelCommand& c : base.sent) EXPECT_FALSE(c.enable);
}

}  // namespace
}  // namespace canefollow
