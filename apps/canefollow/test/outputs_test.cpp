// The output folder of a short trial (spec/interfaces.md, "The output folder of a trial"):
// the columns of log.csv and detections.csv, the keys of summary.json and that its numbers
// are what the log says, config.yaml as a way to run the trial again, and determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "canefollow/config/config_yaml.hpp"
#include "e2e_util.hpp"
#include "sim_trial.hpp"
#include "trial_checks.hpp"

namespace canefollow::e2e {
namespace {

namespace fs = std::filesystem;

constexpr double kDurationS = 15.0;
const std::string kTrialArgs = "sim --duration 15 --no-figures --quiet";

// Every column spec/interfaces.md lists for log.csv, in its order.
const std::vector<std::string> kLogColumns = {"t_s",
                                              "true_body_x_m",
                                              "true_body_y_m",
                                              "true_body_theta_rad",
                                              "true_phc_x_m",
                                              "true_phc_y_m",
                                              "true_phc_theta_rad",
                                              "true_left_x_m",
                                              "true_left_y_m",
                                              "true_left_theta_rad",
                                              "true_right_x_m",
                                              "true_right_y_m",
                                              "true_right_theta_rad",
                                              "raw_left_x_m",
                                              "raw_left_y_m",
                                              "raw_left_theta_rad",
                                              "raw_right_x_m",
                                              "raw_right_y_m",
                                              "raw_right_theta_rad",
                                              "raw_phc_x_m",
                                              "raw_phc_y_m",
                                              "raw_phc_theta_rad",
                                              "est_phc_x_m",
                                              "est_phc_y_m",
                                              "est_phc_theta_rad",
                                              "target_x_m",
                                              "target_y_m",
                                              "target_theta_rad",
                                              "err_x_m",
                                              "err_y_m",
                                              "err_theta_rad",
                                              "cmd_vx_mps",
                                              "cmd_vy_mps",
                                              "cmd_wz_radps",
                                              "cmd_w1_radps",
                                              "cmd_w2_radps",
                                              "cmd_w3_radps",
                                              "cmd_w4_radps",
                                              "meas_w1_radps",
                                              "meas_w2_radps",
                                              "meas_w3_radps",
                                              "meas_w4_radps",
                                              "force_x_n",
                                              "force_y_n",
                                              "force_z_n",
                                              "left_tags",
                                              "right_tags",
                                              "left_source",
                                              "right_source",
                                              "safety_state"};

const std::vector<std::string> kDetectionColumns = {
    "t_s",           "camera",         "tag_id",         "leg",
    "used",          "p_body_tag_x_m", "p_body_tag_y_m", "p_body_tag_z_m",
    "q_body_tag_w",  "q_body_tag_x",   "q_body_tag_y",   "q_body_tag_z",
    "reproj_err_px", "decision_margin"};

const std::vector<std::string> kStatsKeys = {"x_mean_abs_m", "y_mean_abs_m", "theta_mean_abs_deg",
                                             "xy_mean_m",    "x_rms_m",      "y_rms_m",
                                             "theta_rms_deg"};

/// summary.json without its timing (the only part that may differ between identical runs).
std::string without_timing(const fs::path& summary) {
  Json j = Json::parse(read_text(summary));
  j.members.erase("timing");
  return j.dump();
}

/// One short trial through the program, shared by the tests of this suite.
class TrialOutputs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fresh_dir("outputs");
    const RunResult r = run_canefollow(kTrialArgs + " --out seed1", root_);
    status_ = r.status;
    err_ = r.err;
    if (status_ == 0) {
      log_ = Csv::load(root_ / "seed1" / "log.csv");
      summary_ = Json::parse(read_text(root_ / "seed1" / "summary.json"));
    }
  }
  void SetUp() override { ASSERT_EQ(status_, 0) << err_; }

  static fs::path root_;
  static int status_;
  static std::string err_;
  static Csv log_;
  static Json summary_;
};
fs::path TrialOutputs::root_;
int TrialOutputs::status_ = -1;
std::string TrialOutputs::err_;
Csv TrialOutputs::log_;
Json TrialOutputs::summary_;

TEST_F(TrialOutputs, LogHasEveryListedColumn) {
  for (const std::string& c : kLogColumns) EXPECT_TRUE(log_.has(c)) << "log.csv lacks " << c;
}

TEST_F(TrialOutputs, LogHasOneRowPerTickAndNoEmptyCell) {
  // 15 s at 120 Hz, both ends included: 1801 rows.
  const double expected = kDurationS * 120.0 + 1.0;
  EXPECT_NEAR(static_cast<double>(log_.rows.size()), expected, 2.0);
  for (std::size_t i = 0; i < log_.rows.size(); ++i) {
    ASSERT_EQ(log_.rows[i].size(), log_.header.size()) << "row " << i;
    for (std::size_t c = 0; c < log_.header.size(); ++c)
      ASSERT_FALSE(log_.rows[i][c].empty())
          << "empty cell in row " << i << ", column " << log_.header[c];
  }
  EXPECT_NEAR(log_.num(log_.rows.size() - 1, "t_s"), kDurationS, 2.0 / 120.0);
}

TEST_F(TrialOutputs, LogStatesAndSourcesAreFromTheListedSets) {
  const std::vector<std::string> states = {"idle",    "following", "stopping",
                                           "stopped", "estop",     "fault"};
  const std::vector<std::string> sources = {"detected", "extrapolated", "standing",
                                            "held",     "predicted",    "lost"};
  auto in = [](const std::vector<std::string>& set, const std::string& s) {
    return std::find(set.begin(), set.end(), s) != set.end();
  };
  int following = 0;
  for (std::size_t i = 0; i < log_.rows.size(); ++i) {
    const std::string& st = log_.cell(i, "safety_state");
    EXPECT_TRUE(in(states, st)) << st;
    EXPECT_TRUE(in(sources, log_.cell(i, "left_source"))) << log_.cell(i, "left_source");
    EXPECT_TRUE(in(sources, log_.cell(i, "right_source"))) << log_.cell(i, "right_source");
    following += st == "following" ? 1 : 0;
  }
  // A normal walk: the robot follows for most of it.
  EXPECT_GT(following, static_cast<int>(log_.rows.size()) / 2);
}

TEST_F(TrialOutputs, DetectionsHaveTheListedColumnsAndUnitQuaternions) {
  const Csv det = Csv::load(root_ / "seed1" / "detections.csv");
  for (const std::string& c : kDetectionColumns)
    EXPECT_TRUE(det.has(c)) << "detections.csv lacks " << c;
  ASSERT_GT(det.rows.size(), log_.rows.size()) << "fewer detections than ticks on a walk";
  for (std::size_t i = 0; i < det.rows.size(); ++i) {
    const std::string& leg = det.cell(i, "leg");
    ASSERT_TRUE(leg == "left" || leg == "right" || leg == "none") << leg;
    const std::string& used = det.cell(i, "used");
    ASSERT_TRUE(used == "0" || used == "1") << used;
    const double w = det.num(i, "q_body_tag_w"), qx = det.num(i, "q_body_tag_x");
    const double qy = det.num(i, "q_body_tag_y"), qz = det.num(i, "q_body_tag_z");
    const double norm = std::sqrt(w * w + qx * qx + qy * qy + qz * qz);
    ASSERT_NEAR(norm, 1.0, 1e-6) << "row " << i;
  }
}

TEST_F(TrialOutputs, SummaryHasTheListedKeysAndTheTrialsNames) {
  for (const char* k : {"scenario", "subject", "ground", "method", "sensing", "seed", "duration_s",
                        "distance_m", "mean_speed_mps", "tracking", "tracking_pointfoot",
                        "tracking_self", "segments", "estimation", "detection", "safety", "timing"})
    EXPECT_TRUE(summary_.has(k)) << "summary.json lacks " << k;
  for (const char* t : {"tracking", "tracking_pointfoot", "tracking_self"})
    for (const std::string& k : kStatsKeys)
      EXPECT_TRUE(summary_[t].has(k)) << "summary.json lacks " << t << "." << k;
  for (const char* k : {"x_mean_abs_m", "y_mean_abs_m", "theta_mean_abs_deg"})
    EXPECT_TRUE(summary_["estimation"].has(k)) << k;
  for (const char* k : {"frames", "left_leg_rate", "right_leg_rate"})
    EXPECT_TRUE(summary_["detection"].has(k)) << k;
  for (const char* k : {"max_speed_mps", "max_accel_mps2", "events"})
    EXPECT_TRUE(summary_["safety"].has(k)) << k;
  for (const char* k : {"wall_s", "realtime_factor"}) EXPECT_TRUE(summary_["timing"].has(k)) << k;
  ASSERT_EQ(summary_["segments"].type, Json::Type::kArray);
  ASSERT_FALSE(summary_["segments"].items.empty());
  for (const Json& s : summary_["segments"].items)
    for (const char* k : {"name", "tracking", "tracking_pointfoot", "tracking_self"})
      EXPECT_TRUE(s.has(k)) << "segment lacks " << k;
  // paper-path's first segment (scenarios/paper-path.yaml).
  EXPECT_EQ(summary_["segments"].items[0]["name"].text, "incline");
  // The defaults of spec/interfaces.md's common options.
  EXPECT_EQ(summary_["scenario"].text, "paper-path");
  EXPECT_EQ(summary_["subject"].text, "P1");
  EXPECT_EQ(summary_["ground"].text, "asphalt");
  EXPECT_EQ(summary_["method"].text, "improved");
  EXPECT_EQ(summary_["sensing"].text, "geometric");
  EXPECT_EQ(summary_["seed"].number, 1.0);
  EXPECT_NEAR(summary_["duration_s"].number, kDurationS, 2.0 / 120.0);
  const double rf = summary_["timing"]["realtime_factor"].number;
  const double wall = summary_["timing"]["wall_s"].number;
  EXPECT_NEAR(rf * wall, summary_["duration_s"].number, 1e-3 * summary_["duration_s"].number);
}

/// Mean over the scored rows of f(row), recomputed from log.csv.
template <typename F>
double scored_mean(const Csv& log, F f) {
  const std::size_t scored = log.col("scored");
  double sum = 0.0;
  long n = 0;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    if (log.rows[i][scored] != "1") continue;
    const double v = f(i);
    if (!std::isfinite(v)) continue;  // ErrorAccumulator skips non-finite samples
    sum += v;
    ++n;
  }
  return n > 0 ? sum / static_cast<double>(n) : std::nan("");
}

TEST_F(TrialOutputs, SummaryTrackingIsTheMeanOfTheLoggedErrorsOverScoredTicks) {
  const double x =
      scored_mean(log_, [&](std::size_t i) { return std::abs(log_.num(i, "err_x_m")); });
  const double y =
      scored_mean(log_, [&](std::size_t i) { return std::abs(log_.num(i, "err_y_m")); });
  const double th = scored_mean(log_, [&](std::size_t i) {
    return std::abs(log_.num(i, "err_theta_rad")) * 180.0 / std::numbers::pi;
  });
  const double xy = scored_mean(log_, [&](std::size_t i) {
    return std::hypot(log_.num(i, "err_x_m"), log_.num(i, "err_y_m"));
  });
  ASSERT_TRUE(std::isfinite(x));
  ASSERT_GT(x, 0.0);
  // summary.json prints 6 significant digits ({:.6g}): a relative rounding of up to 5e-6.
  const Json& tr = summary_["tracking"];
  EXPECT_NEAR(tr["x_mean_abs_m"].number, x, 5e-6 * x);
  EXPECT_NEAR(tr["y_mean_abs_m"].number, y, 5e-6 * y);
  EXPECT_NEAR(tr["theta_mean_abs_deg"].number, th, 5e-6 * th);
  EXPECT_NEAR(tr["xy_mean_m"].number, xy, 5e-6 * xy);
}

TEST_F(TrialOutputs, SummaryEstimationIsTheRawEstimateAgainstTheTruthAtCaptureTime) {
  // The raw estimate describes the frames' capture time (t_capture_s, 20-30 ms before the
  // tick): summary.json's estimation is its mean error against the truth of that time, which
  // log.csv carries as true_phc_capture_*.
  const double x = scored_mean(log_, [&](std::size_t i) {
    return std::abs(log_.num(i, "true_phc_capture_x_m") - log_.num(i, "raw_phc_x_m"));
  });
  const double y = scored_mean(log_, [&](std::size_t i) {
    return std::abs(log_.num(i, "true_phc_capture_y_m") - log_.num(i, "raw_phc_y_m"));
  });
  ASSERT_TRUE(std::isfinite(x));
  ASSERT_GT(x, 0.0);
  EXPECT_NEAR(summary_["estimation"]["x_mean_abs_m"].number, x, 5e-6 * x);
  EXPECT_NEAR(summary_["estimation"]["y_mean_abs_m"].number, y, 5e-6 * y);
  // Capture times precede the tick by the camera latency (20 +- 4 ms, plus up to a frame
  // period of free-running phase), never follow it.
  double lag_sum = 0.0;
  long n = 0;
  for (std::size_t i = 0; i < log_.rows.size(); ++i) {
    const double lag = log_.num(i, "t_s") - log_.num(i, "t_capture_s");
    EXPECT_GE(lag, 0.0) << "row " << i;
    if (log_.num(i, "t_s") > 1.0) {
      lag_sum += lag;
      ++n;
    }
  }
  ASSERT_GT(n, 0);
  EXPECT_GT(lag_sum / static_cast<double>(n), 0.015);
  EXPECT_LT(lag_sum / static_cast<double>(n), 0.035);
  // Scored against the tick's truth instead, the same estimate looks worse: the swing of the
  // legs over the latency (the reason for the capture-time truth).
  const double x_tick = scored_mean(log_, [&](std::size_t i) {
    return std::abs(log_.num(i, "true_phc_x_m") - log_.num(i, "raw_phc_x_m"));
  });
  EXPECT_GT(x_tick, 1.3 * x);
}

TEST_F(TrialOutputs, SummaryDetectionCountsTheLogsTicksAndLegRates) {
  EXPECT_EQ(summary_["detection"]["frames"].number, static_cast<double>(log_.rows.size()));
  double left = 0.0, right = 0.0;
  for (std::size_t i = 0; i < log_.rows.size(); ++i) {
    left += log_.num(i, "left_tags") > 0.0 ? 1.0 : 0.0;
    right += log_.num(i, "right_tags") > 0.0 ? 1.0 : 0.0;
  }
  const auto n = static_cast<double>(log_.rows.size());
  EXPECT_NEAR(summary_["detection"]["left_leg_rate"].number, left / n, 1e-5);
  EXPECT_NEAR(summary_["detection"]["right_leg_rate"].number, right / n, 1e-5);
}

// The loop's timing (docs/timing.md): timing.csv has one row per tick of log.csv at the same
// times, and summary.json's frame ages are the log's: the median and p99 by nearest rank
// (the ceil(q n)-th smallest, sorted here independently) and the maximum of
// capture_to_command_s, in ms at 6 significant digits. A simulated trial's clock never runs
// late, so no deadline is missed; each stage's p50 <= p99 <= max.
TEST_F(TrialOutputs, TimingCsvAndSummaryLoopAreTheLogsTicksAndFrameAges) {
  const Csv timing = Csv::load(root_ / "seed1" / "timing.csv");
  ASSERT_EQ(timing.rows.size(), log_.rows.size());
  for (std::size_t i = 0; i < log_.rows.size(); ++i)
    ASSERT_EQ(timing.cell(i, "t_s"), log_.cell(i, "t_s")) << "row " << i;
  std::vector<double> ages;
  double misses = 0.0;
  for (std::size_t i = 0; i < log_.rows.size(); ++i) {
    const double a = log_.num(i, "capture_to_command_s");
    if (!std::isnan(a)) ages.push_back(1e3 * a);
    misses += log_.num(i, "deadline_miss");
  }
  ASSERT_GT(ages.size(), log_.rows.size() / 2);
  std::sort(ages.begin(), ages.end());
  auto rank = [&](double q) {
    return ages[static_cast<std::size_t>(std::ceil(q * static_cast<double>(ages.size()))) - 1];
  };
  const Json& loop = summary_["loop"];
  EXPECT_NEAR(loop["capture_to_command_ms"]["p50"].number, rank(0.50), 1e-5 * rank(0.50));
  EXPECT_NEAR(loop["capture_to_command_ms"]["p99"].number, rank(0.99), 1e-5 * rank(0.99));
  EXPECT_NEAR(loop["capture_to_command_ms"]["max"].number, ages.back(), 1e-5 * ages.back());
  EXPECT_EQ(misses, 0.0);
  EXPECT_EQ(loop["deadline_misses"].number, 0.0);
  for (const char* stage : {"read", "detect", "pose", "fuse", "control", "write", "total"}) {
    const Json& q = summary_["timing"]["stages_ms"][stage];
    EXPECT_LE(q["p50"].number, q["p99"].number) << stage;
    EXPECT_LE(q["p99"].number, q["max"].number) << stage;
  }
}

TEST_F(TrialOutputs, CommandsStayWithinTheLimits) {
  expect_within_limits(log_, default_config(), "paper-path 15 s");
  // The summary's maxima are the log's.
  const std::vector<double> v = commanded_speed(log_);
  double v_max = 0.0;
  for (double s : v) v_max = std::max(v_max, s);
  EXPECT_NEAR(summary_["safety"]["max_speed_mps"].number, v_max, 1e-5 * v_max + 1e-9);
}

TEST_F(TrialOutputs, LibraryRunWritesTheSameLogAndExactStatistics) {
  // run_trial in this process with the options the program uses by default.
  const fs::path out = root_ / "library";
  TrialOptions o;
  o.duration_s = kDurationS;
  o.out_dir = out;
  o.quiet = true;
  o.figures = false;
  const TrialResult r = run_trial(default_config(), o);
  EXPECT_EQ(read_text(out / "log.csv"), read_text(root_ / "seed1" / "log.csv"));
  const double x =
      scored_mean(log_, [&](std::size_t i) { return std::abs(log_.num(i, "err_x_m")); });
  EXPECT_NEAR(r.overall.tracking.x_mean_abs_m, x, 1e-6 * x);
  EXPECT_EQ(r.frames, static_cast<long>(log_.rows.size()));
}

TEST_F(TrialOutputs, ConfigYamlLoadsBackAndRerunsToTheSameSummary) {
  const fs::path cfg_path = root_ / "seed1" / "config.yaml";
  Config cfg;
  ASSERT_NO_THROW(cfg = load_config(cfg_path.string()));
  // It is the full configuration: emitting what was loaded gives the file back.
  EXPECT_EQ(config_to_yaml(cfg), read_text(cfg_path));
  const RunResult r =
      run_canefollow(kTrialArgs + " --config seed1/config.yaml --out from_config", root_);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(without_timing(root_ / "from_config" / "summary.json"),
            without_timing(root_ / "seed1" / "summary.json"));
}

TEST_F(TrialOutputs, SameSeedTwiceGivesIdenticalLogBytes) {
  const RunResult r = run_canefollow(kTrialArgs + " --seed 1 --out again", root_);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_text(root_ / "again" / "log.csv"), read_text(root_ / "seed1" / "log.csv"));
  EXPECT_EQ(read_text(root_ / "again" / "detections.csv"),
            read_text(root_ / "seed1" / "detections.csv"));
}

TEST_F(TrialOutputs, DifferentSeedGivesADifferentLog) {
  const RunResult r = run_canefollow(kTrialArgs + " --seed 2 --out seed2", root_);
  ASSERT_EQ(r.status, 0) << r.err;
  const Csv other = Csv::load(root_ / "seed2" / "log.csv");
  ASSERT_EQ(other.rows.size(), log_.rows.size());
  // The noise differs: the estimates differ on most ticks where both have one.
  const std::vector<double> a = log_.column("raw_phc_x_m");
  const std::vector<double> b = other.column("raw_phc_x_m");
  int both = 0, differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i]) || !std::isfinite(b[i])) continue;
    ++both;
    differ += a[i] != b[i] ? 1 : 0;
  }
  ASSERT_GT(both, 100);
  EXPECT_GT(differ, both / 2);
  EXPECT_EQ(Json::parse(read_text(root_ / "seed2" / "summary.json"))["seed"].number, 2.0);
}

}  // namespace
}  // namespace canefollow::e2e
