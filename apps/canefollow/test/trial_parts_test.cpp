// The parts of a simulated trial apart from the program: summary.json as nlohmann-json
// writes it (summary_json.cpp), and Test 1's velocity bench through the one loop
// (bench_velocity.cpp, RunLimits::command_source).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "canefollow/config/config.hpp"
#include "sim_trial.hpp"

namespace canefollow {
namespace {

using Json = nlohmann::ordered_json;

TEST(SummaryJson, NumbersAtSixDigitsTimesAtFourDecimalsAndNonFiniteAsNull) {
  TrialResult r;
  r.scenario = "with \"quotes\" and \\";
  r.duration_s = 1.0 / 3.0;
  r.overall.tracking.samples = 7;
  r.overall.tracking.x_mean_abs_m = std::numeric_limits<double>::quiet_NaN();
  r.events.push_back({12.345678, "following", "stopping", "person lost"});
  TransientRecord t;
  t.kind = "stop";
  t.t_s = 3.0;
  t.t_overshoot_s = std::numeric_limits<double>::quiet_NaN();  // was written as a bare nan
  t.recovery_s = std::numeric_limits<double>::infinity();
  r.transients.push_back(t);
  CameraHealthRecord c;
  c.name = "cam\xff";  // not UTF-8: written with U+FFFD, the summary still written
  r.cameras.push_back(c);
  const Json j = Json::parse(summary_json(r));
  EXPECT_EQ(j["scenario"], r.scenario);                // escaped and read back as it was
  EXPECT_EQ(j["duration_s"].get<double>(), 0.333333);  // "{:.6g}" of 1/3
  EXPECT_EQ(j["tracking"]["samples"], 7);
  EXPECT_TRUE(j["tracking"]["x_mean_abs_m"].is_null());
  EXPECT_EQ(j["safety"]["events"][0]["t_s"].get<double>(), 12.3457);  // "{:.4f}"
  EXPECT_TRUE(j["transients"]["events"][0]["t_overshoot_s"].is_null());
  EXPECT_TRUE(j["transients"]["events"][0]["recovery_s"].is_null());
  EXPECT_EQ(j["health"]["cameras"][0]["name"], "cam\xef\xbf\xbd");
  EXPECT_TRUE(j["world"].is_null());  // no world_json
  // The keys in the order of spec/interfaces.md, as the file has always had them.
  std::string keys;
  for (const auto& [k, v] : j.items()) keys += k + " ";
  EXPECT_EQ(keys,
            "scenario subject ground method sensing seed duration_s distance_m mean_speed_mps "
            "tracking tracking_pointfoot tracking_self segments estimation detection safety "
            "acquired never_acquired time_to_acquire_s health transients user_lost link loop "
            "velocity_tracking timing interrupted world ");
}

// Test 1 runs through run_following with the bench sending the profile to the simulated base.
// 12 s of bench-velocity: a 2 s pause, then 10 s of its first segment (x, 0.5 m/s, 0.2 Hz).
TEST(VelocityBench, TheLoopRunsTheBenchAndTheBaseFollowsTheProfile) {
  TrialOptions opts;
  opts.scenario = "bench-velocity";
  opts.duration_s = 12.0;
  opts.quiet = true;
  opts.figures = false;
  const TrialResult r = run_trial(default_config(), opts);
  // Ticks at 0, 1/120, ..., 12 s: 1441, each one a tick of the loop.
  EXPECT_EQ(r.frames, 1441);
  EXPECT_EQ(r.loop.ticks, 1441);
  EXPECT_NEAR(r.duration_s, 12.0, 1e-9);
  EXPECT_FALSE(r.follows);
  ASSERT_EQ(r.velocity_tracking.size(), 18u);
  const VelocitySegmentResult& x = r.velocity_tracking[0];
  EXPECT_EQ(x.axis, "x");
  // The segment's ticks from t = 2 s (tick 240, exactly 2.0 in doubles) to 12 s: 1201.
  EXPECT_EQ(x.samples, 1201);
  // The profile's peak, 0.5 m/s at t = 2 + 1/(4 f) = 3.25 s (a tick: 390/120), was sent.
  EXPECT_NEAR(r.max_speed_mps, 0.5, 1e-9);
  // The base follows: the whole 25 s segment's mean |commanded - realised| is 0.0103 m/s in
  // the full bench (0.0104 over these 10 s); a base the bench's command never reached would
  // be off by the profile's own mean |0.5 sin|, 2 * 0.5 / pi = 0.32 m/s.
  EXPECT_LT(x.mean_abs_error, 0.02);
  EXPECT_GT(x.mean_abs_error, 0.0);
  // The segments not reached are empty.
  EXPECT_EQ(r.velocity_tracking[1].samples, 0);
}

}  // namespace
}  // namespace canefollow
