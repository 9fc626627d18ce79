// The calibrated paper baseline (paper_calibration.hpp, docs/metrics.md): its offset file, the
// offset computed from pooled errors, and a trial that applies it to the control target while
// scoring against the configured one.
#include "paper_calibration.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "canefollow/config/config_yaml.hpp"
#include "commands.hpp"
#include "e2e_util.hpp"

namespace canefollow {
namespace {

using ::testing::HasSubstr;

using e2e::fresh_dir;

std::string usage_error(const std::filesystem::path& p) {
  try {
    load_paper_calibration(p);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PaperCalibration, TheFileWrittenIsTheFileRead) {
  const auto dir = fresh_dir("paper_calibration_file");
  PooledSignedMean m;
  m.x_m = 0.04623;
  m.y_m = -0.00311;
  m.theta_deg = 0.2514;
  m.samples = 1000;
  m.trials = 4;
  write_text_file(dir / "c.yaml", paper_calibration_yaml(target_offset_from(m, 1.0), m, "ideal"));
  const TargetConfig t = load_paper_calibration(dir / "c.yaml");
  EXPECT_DOUBLE_EQ(t.x_m, 0.04623);  // 5 decimals of metres kept (0.01 mm)
  EXPECT_DOUBLE_EQ(t.y_m, -0.00311);
  EXPECT_DOUBLE_EQ(t.theta_deg, 0.2514);
}

TEST(PaperCalibration, OffsetIsThePooledMeanMirroredForTheLeftSide) {
  PooledSignedMean m;
  m.x_m = 0.05;
  m.y_m = 0.01;
  m.theta_deg = 2.0;
  // e = target - body: the body sits at target - e on average, so the target moves by +e.
  const TargetConfig right = target_offset_from(m, 1.0);
  EXPECT_EQ(right.x_m, 0.05);
  EXPECT_EQ(right.y_m, 0.01);
  EXPECT_EQ(right.theta_deg, 2.0);
  // side: left mirrors control.target's y and theta into the body frame (Config::target_body).
  const TargetConfig left = target_offset_from(m, -1.0);
  EXPECT_EQ(left.x_m, 0.05);
  EXPECT_EQ(left.y_m, -0.01);
  EXPECT_EQ(left.theta_deg, -2.0);
}

TEST(PaperCalibration, ABadFileIsOneLineNamingTheKeyAndTheRange) {
  const auto dir = fresh_dir("paper_calibration_bad");
  std::ofstream(dir / "big.yaml") << "target_offset: {x_m: 0.5, y_m: 0.0, theta_deg: 0.0}\n";
  EXPECT_THAT(usage_error(dir / "big.yaml"),
              HasSubstr("target_offset.x_m: '0.5' is not allowed; allowed: [-0.3, 0.3] m"));
  std::ofstream(dir / "missing.yaml") << "target_offset: {x_m: 0.01, y_m: 0.0}\n";
  EXPECT_THAT(usage_error(dir / "missing.yaml"), HasSubstr("target_offset.theta_deg"));
  EXPECT_THAT(usage_error(dir / "none.yaml"), HasSubstr("cannot read"));
}

TEST(PaperCalibration, TheTrialMovesTheControlTargetByExactlyTheOffset) {
  const auto dir = fresh_dir("paper_calibration_trial");
  Config cfg = default_config();
  cfg.method = Method::kPaper;
  TrialOptions t;
  t.scenario = "straight";
  t.duration_s = 1.0;
  t.quiet = true;
  t.figures = false;
  t.mcap = false;
  t.out_dir = dir;
  t.target_offset = {0.05, -0.02, 1.5};
  t.method_label = kPaperCalibrated;
  const TrialResult r = run_trial(cfg, t);
  EXPECT_EQ(r.method, "paper-calibrated");
  // The robot ran with the moved target (its config.yaml) ...
  const Config ran = load_config((dir / "config.yaml").string());
  EXPECT_NEAR(ran.control.target.x_m, cfg.control.target.x_m + 0.05, 1e-12);
  EXPECT_NEAR(ran.control.target.y_m, cfg.control.target.y_m - 0.02, 1e-12);
  EXPECT_NEAR(ran.control.target.theta_deg, cfg.control.target.theta_deg + 1.5, 1e-12);
  // ... and was scored against the configured one (log.csv's target columns).
  std::ifstream log(dir / "log.csv");
  std::string header, row;
  std::getline(log, header);
  std::getline(log, row);
  auto column = [](const std::string& line, std::size_t i) {
    std::stringstream ss(line);
    std::string cell;
    for (std::size_t k = 0; k <= i; ++k) std::getline(ss, cell, ',');
    return cell;
  };
  std::size_t ix = 0;
  for (std::size_t i = 0;; ++i) {
    const std::string name = column(header, i);
    if (name == "target_x_m") {
      ix = i;
      break;
    }
    ASSERT_LT(i, 200u) << "no target_x_m column";
  }
  EXPECT_NEAR(std::stod(column(row, ix)), cfg.control.target.x_m, 1e-9);
  EXPECT_NEAR(std::stod(column(row, ix + 1)), cfg.control.target.y_m, 1e-9);
}

}  // namespace
}  // namespace canefollow
