// The project's claim (README, docs/improved-method.md): on the paper's path the improved
// method follows the user's body markedly better than the paper's method, with no worse
// heading. A short cut of paper-path (40 s: the incline segment), subject P1, asphalt, seed 1.
#include <gtest/gtest.h>

#include "canefollow/config/config.hpp"
#include "sim_trial.hpp"

namespace canefollow {
namespace {

TrialResult paper_path_40s(Method method) {
  Config cfg = default_config();
  cfg.method = method;
  TrialOptions o;
  o.scenario = "paper-path";
  o.subject = "P1";
  o.ground = "asphalt";
  o.seed = 1;
  o.duration_s = 40.0;
  o.quiet = true;
  o.figures = false;
  return run_trial(cfg, o);
}

TEST(Claim, ImprovedMethodTracksTheBodyAtLeastOneAndAHalfTimesBetterThanThePaper) {
  const TrialResult paper = paper_path_40s(Method::kPaper);
  const TrialResult improved = paper_path_40s(Method::kImproved);
  ASSERT_EQ(paper.method, "paper");
  ASSERT_EQ(improved.method, "improved");
  // Both ran the same walk, fully scored.
  ASSERT_GT(paper.overall.tracking.samples, 4000u);
  EXPECT_EQ(paper.overall.tracking.samples, improved.overall.tracking.samples);
  EXPECT_NEAR(paper.distance_m, improved.distance_m, 1e-9);
  const ErrorStats& p = paper.overall.tracking;
  const ErrorStats& i = improved.overall.tracking;
  EXPECT_LE(1.5 * i.xy_mean_m, p.xy_mean_m)
      << "improved |xy| " << i.xy_mean_m << " m, paper " << p.xy_mean_m << " m";
  EXPECT_LE(i.theta_mean_abs_deg, p.theta_mean_abs_deg)
      << "improved theta " << i.theta_mean_abs_deg << " deg, paper " << p.theta_mean_abs_deg;
  // Neither loses the user on a plain walk.
  EXPECT_EQ(paper.events.size(), 1u);
  EXPECT_EQ(improved.events.size(), 1u);
  RecordProperty("paper_xy_mean_m", std::to_string(p.xy_mean_m));
  RecordProperty("improved_xy_mean_m", std::to_string(i.xy_mean_m));
  RecordProperty("paper_theta_deg", std::to_string(p.theta_mean_abs_deg));
  RecordProperty("improved_theta_deg", std::to_string(i.theta_mean_abs_deg));
}

}  // namespace
}  // namespace canefollow
