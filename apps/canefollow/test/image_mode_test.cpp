// Image mode agrees with geometric mode (spec/simulation.md, "Both modes must agree"): the
// same short trial with rendered images and the real detector, and with projected corners,
// detects each leg on a good share of ticks and estimates the point-foot pose with errors of
// the same order. Image mode runs at ~0.2x real time here (measured: 31 s wall for both 6 s
// trials on the shared 2-core machine): this target is labelled "slow".
#include <gtest/gtest.h>

#include "canefollow/config/config.hpp"
#include "sim_trial.hpp"

namespace canefollow {
namespace {

TrialResult straight_6s(const std::string& sensing) {
  TrialOptions o;
  o.scenario = "straight";
  o.sensing = sensing;
  o.seed = 1;
  o.duration_s = 6.0;
  o.quiet = true;
  o.figures = false;
  return run_trial(default_config(), o);
}

TEST(ImageMode, AgreesWithGeometricModeOnAShortStraightWalk) {
  const TrialResult image = straight_6s("image");
  const TrialResult geometric = straight_6s("geometric");
  ASSERT_EQ(image.sensing, "image");
  ASSERT_EQ(geometric.sensing, "geometric");
  ASSERT_EQ(image.frames, geometric.frames);
  // The person stands for the first 2 s (start_delay_s), the far leg hidden behind the near
  // one, so over 6 s the far leg is seen on about half the ticks (measured: left 0.57 image,
  // 0.59 geometric; right 0.98 and 0.98; raw estimate 0.59 cm image, 0.52 cm geometric).
  for (const TrialResult* r : {&image, &geometric}) {
    EXPECT_GT(r->left_leg_rate, 0.3) << r->sensing;
    EXPECT_GT(r->right_leg_rate, 0.3) << r->sensing;
  }
  EXPECT_GT(image.left_leg_rate / geometric.left_leg_rate, 0.5);
  EXPECT_LT(image.left_leg_rate / geometric.left_leg_rate, 2.0);
  EXPECT_GT(image.right_leg_rate / geometric.right_leg_rate, 0.5);
  EXPECT_LT(image.right_leg_rate / geometric.right_leg_rate, 2.0);
  const double ei = image.estimation.xy_mean_m;
  const double eg = geometric.estimation.xy_mean_m;
  ASSERT_GT(eg, 0.0);
  EXPECT_GT(ei / eg, 0.33) << "image " << ei << " m, geometric " << eg << " m";
  EXPECT_LT(ei / eg, 3.0) << "image " << ei << " m, geometric " << eg << " m";
  // Both follow (the person is acquired in both).
  EXPECT_FALSE(image.events.empty());
  EXPECT_FALSE(geometric.events.empty());
  RecordProperty("image_xy_mean_m", std::to_string(ei));
  RecordProperty("geometric_xy_mean_m", std::to_string(eg));
  RecordProperty("image_left_rate", std::to_string(image.left_leg_rate));
  RecordProperty("geometric_left_rate", std::to_string(geometric.left_leg_rate));
  RecordProperty("image_right_rate", std::to_string(image.right_leg_rate));
  RecordProperty("geometric_right_rate", std::to_string(geometric.right_leg_rate));
}

}  // namespace
}  // namespace canefollow
