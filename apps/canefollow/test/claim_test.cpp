// The project's claim (README, docs/results.md): over the paper's path the improved method's
// mean Euclidean `tracking` error is at least 1.9 times lower than the paper's method's for
// every subject and ground, with no worse heading. Checked out of sample: the improved
// method's parameters were chosen on P1, seed 1 (in-sample), and docs/results.md's
// Experiment 1 ran seeds 1 and 2; here subjects P3 and P5 with seeds 7 and 11 (held out), one
// on each ground, over the whole path (176 s; four trials, 6-11 s on a busy 2-core machine).
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "canefollow/config/config.hpp"
#include "sim_trial.hpp"

namespace canefollow {
namespace {

TrialResult paper_path(Method method, const char* subject, const char* ground, std::uint64_t seed) {
  Config cfg = default_config();
  cfg.method = method;
  TrialOptions o;
  o.scenario = "paper-path";
  o.subject = subject;
  o.ground = ground;
  o.seed = seed;
  o.quiet = true;
  o.figures = false;
  return run_trial(cfg, o);
}

struct HeldOut {
  const char* subject;
  const char* ground;
  std::uint64_t seed;
};

TEST(Claim, ImprovedMethodTracksTheBody1Point9TimesBetterThanThePaperOnHeldOutSubjectsAndSeeds) {
  // P3 brick is docs/results.md's weakest cell (ratio 1.89 over seeds 1 and 2). Measured here:
  // P3 / brick / seed 7: paper 5.88 cm, improved 3.02 cm (1.95x); P5 / asphalt / seed 11:
  // paper 7.25 cm, improved 3.44 cm (2.11x). The bound is the README's 1.9.
  for (const HeldOut& h : {HeldOut{"P3", "brick", 7}, HeldOut{"P5", "asphalt", 11}}) {
    SCOPED_TRACE(std::string(h.subject) + " / " + h.ground + " / seed " + std::to_string(h.seed));
    const TrialResult paper = paper_path(Method::kPaper, h.subject, h.ground, h.seed);
    const TrialResult improved = paper_path(Method::kImproved, h.subject, h.ground, h.seed);
    ASSERT_EQ(paper.method, "paper");
    ASSERT_EQ(improved.method, "improved");
    // Both ran the same walk, fully scored (about 20000 ticks over 176 s).
    ASSERT_GT(paper.overall.tracking.samples, 15000u);
    EXPECT_EQ(paper.overall.tracking.samples, improved.overall.tracking.samples);
    EXPECT_NEAR(paper.distance_m, improved.distance_m, 1e-9);
    const ErrorStats& p = paper.overall.tracking;
    const ErrorStats& i = improved.overall.tracking;
    EXPECT_LE(1.9 * i.xy_mean_m, p.xy_mean_m)
        << "improved |xy| " << i.xy_mean_m << " m, paper " << p.xy_mean_m << " m";
    EXPECT_LE(i.theta_mean_abs_deg, p.theta_mean_abs_deg)
        << "improved theta " << i.theta_mean_abs_deg << " deg, paper " << p.theta_mean_abs_deg;
    // Neither loses the user on a plain walk.
    EXPECT_EQ(paper.events.size(), 1u);
    EXPECT_EQ(improved.events.size(), 1u);
    const std::string key = std::string(h.subject) + "_" + h.ground + "_";
    RecordProperty(key + "paper_xy_mean_m", std::to_string(p.xy_mean_m));
    RecordProperty(key + "improved_xy_mean_m", std::to_string(i.xy_mean_m));
    RecordProperty(key + "paper_theta_deg", std::to_string(p.theta_mean_abs_deg));
    RecordProperty(key + "improved_theta_deg", std::to_string(i.theta_mean_abs_deg));
  }
}

}  // namespace
}  // namespace canefollow
