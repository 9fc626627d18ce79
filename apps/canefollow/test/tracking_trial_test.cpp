// Tracking detection in the loop (docs/perception.md, "Tracking detection"): a short
// image-mode trial (`canefollow sim --sensing image --duration 3`) detects each leg on as
// large a share of the ticks with detector.tracking on as with full-frame detection. Image
// mode runs at about 0.1x real time here (two 3 s trials: about a minute): labelled "slow".
#include <gtest/gtest.h>

#include <cmath>

#include "canefollow/config/config.hpp"
#include "sim_trial.hpp"

namespace canefollow {
namespace {

TrialResult image_trial(Switch tracking) {
  Config cfg = default_config();
  cfg.detector.tracking = tracking;
  TrialOptions o;
  o.sensing = "image";
  o.seed = 1;
  o.duration_s = 3.0;
  o.quiet = true;
  o.figures = false;
  return run_trial(cfg, o);
}

TEST(TrackingTrial, DetectsEachLegOnTheShareOfTicksFullFrameDetectionDoes) {
  const TrialResult full = image_trial(Switch::kOff);
  const TrialResult tracking = image_trial(Switch::kOn);
  ASSERT_EQ(full.frames, tracking.frames);
  // Measured (seed 1, paper-path, 361 ticks): full frame left 0.269, right 0.989; tracking
  // left 0.274, right 0.989 (5 s, windows with a 4 cm margin: left 0.496 / 0.498, right
  // 0.975 / 0.978). The windows hold every tag of a tracked leg; a leg that reappears away
  // from its prediction waits for the next full search (up to 1 / full_search_hz = 1 s while
  // the other leg is tracked). Bound: 0.03 of the ticks either way (11 of 361).
  EXPECT_GT(full.left_leg_rate, 0.2);
  EXPECT_GT(full.right_leg_rate, 0.5);
  EXPECT_NEAR(tracking.left_leg_rate, full.left_leg_rate, 0.03);
  EXPECT_NEAR(tracking.right_leg_rate, full.right_leg_rate, 0.03);
  RecordProperty("full_left_rate", std::to_string(full.left_leg_rate));
  RecordProperty("full_right_rate", std::to_string(full.right_leg_rate));
  RecordProperty("tracking_left_rate", std::to_string(tracking.left_leg_rate));
  RecordProperty("tracking_right_rate", std::to_string(tracking.right_leg_rate));
}

}  // namespace
}  // namespace canefollow
