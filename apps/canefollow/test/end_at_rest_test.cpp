// EndAtRestWhenCamerasEnd (end_at_rest.hpp): a run whose cameras have all ended goes on without
// frames until the safety supervisor has the robot at rest, then ends.
#include "end_at_rest.hpp"

#include <gtest/gtest.h>

namespace canefollow {
namespace {

/// Cameras that deliver one frame per read until `frames_left` runs out, then end.
class EndingCameras final : public CameraSource {
 public:
  bool read(double /*t_s*/, std::vector<CameraFrame>& frames) override {
    frames.clear();
    if (frames_left == 0) return false;
    --frames_left;
    frames.emplace_back();
    return true;
  }
  int frames_left = 0;
};

class CountingObserver final : public TickObserver {
 public:
  void on_tick(const TickRecord&) override { ++ticks; }
  int ticks = 0;
};

/// One tick of the run: read, then the tick's state observed (as run_following does).
bool tick(EndAtRestWhenCamerasEnd& end, double t_s, SafetyState state) {
  std::vector<CameraFrame> frames;
  if (!end.read(t_s, frames)) return false;
  TickCommand cmd;
  cmd.state = state;
  TickRecord rec;
  rec.command = &cmd;
  end.on_tick(rec);
  return true;
}

TEST(EndAtRest, ARunWhoseCamerasEndWhileFollowingGoesOnUntilTheRobotIsAtRest) {
  EndingCameras cameras;
  cameras.frames_left = 2;
  CountingObserver observer;
  EndAtRestWhenCamerasEnd end(cameras, observer, 3.0, /*quiet=*/true);
  EXPECT_TRUE(tick(end, 0.00, SafetyState::kFollowing));
  EXPECT_TRUE(tick(end, 0.01, SafetyState::kFollowing));
  EXPECT_FALSE(end.cameras_ended());
  // The cameras have ended: ticks without frames while following and stopping, none at rest.
  std::vector<CameraFrame> frames(1);
  EXPECT_TRUE(end.read(0.02, frames));
  EXPECT_TRUE(frames.empty());
  EXPECT_TRUE(end.cameras_ended());
  EXPECT_TRUE(tick(end, 0.5, SafetyState::kStopping));
  EXPECT_TRUE(tick(end, 1.0, SafetyState::kStopped));
  EXPECT_FALSE(tick(end, 1.01, SafetyState::kStopped));
  EXPECT_EQ(observer.ticks, 4);  // every tick reached the program's observer
}

TEST(EndAtRest, ARunAtRestWhenItsCamerasEndEndsAtOnce) {
  EndingCameras cameras;
  cameras.frames_left = 1;
  CountingObserver observer;
  EndAtRestWhenCamerasEnd end(cameras, observer, 3.0, /*quiet=*/true);
  EXPECT_TRUE(tick(end, 0.0, SafetyState::kIdle));  // never acquired the person
  EXPECT_FALSE(tick(end, 0.01, SafetyState::kIdle));
}

// A robot that never comes to rest (a base that does not report its wheels) still ends: at
// the bound after the cameras ended (stop_bound_s: 0.5 s lost + 2 m/s / 1.5 m/s^2 + 1 s with
// the default configuration).
TEST(EndAtRest, ARobotThatNeverComesToRestEndsAtTheBound) {
  const Config cfg;
  EXPECT_NEAR(stop_bound_s(cfg), 0.5 + 2.0 / 1.5 + 1.0, 1e-12);
  EndingCameras cameras;
  cameras.frames_left = 1;
  CountingObserver observer;
  EndAtRestWhenCamerasEnd end(cameras, observer, 2.0, /*quiet=*/true);
  EXPECT_TRUE(tick(end, -0.01, SafetyState::kStopping));
  EXPECT_TRUE(tick(end, 0.0, SafetyState::kStopping));  // the cameras ended here, at 0 s
  EXPECT_TRUE(tick(end, 2.0, SafetyState::kStopping));
  EXPECT_FALSE(tick(end, 2.01, SafetyState::kStopping));
}

}  // namespace
}  // namespace canefollow
