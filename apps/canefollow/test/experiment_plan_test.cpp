// `experiment --plan` and `--collect` without running a trial (experiment_plan.hpp,
// experiment_results.hpp): the trials an experiment plans, the `sim` line of one trial, and
// results.csv's rows from a summary.json read by key, with the key named when one is missing,
// of the wrong type, or the file is not the planned trial's. The end-to-end check (plan, GNU
// parallel, collect against the in-process run) is test/plan_parallel_test.sh.
#include "experiment_plan.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "canefollow/sim/subject.hpp"
#include "experiment_results.hpp"
#include "sim_trial.hpp"

namespace canefollow {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

std::string rows_error(const json& summary) {
  CollectedTrial c;
  try {
    rows_from_summary(summary, c);
  } catch (const SummaryError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ExperimentPlan, Exp1AndExp2PlanTheirTrialsEachInAFolderOfItsOwn) {
  ExperimentOptions o;
  o.name = "exp1";
  // docs/experiments.md: P1..P6 x asphalt, brick x --trials (2) x 3 methods.
  const auto exp1 = plan_experiment(o);
  EXPECT_EQ(exp1.size(), 6u * 2u * 2u * 3u);
  o.name = "exp2";
  // P1, P3, P6 x their seven Table I speeds x 3 methods.
  const auto exp2 = plan_experiment(o);
  ASSERT_EQ(exp2.size(), 3u * 7u * 3u);
  // Every trial of an experiment writes a folder of its own.
  std::set<std::string> exp2_folders;
  for (const PlannedTrial& t : exp2) exp2_folders.insert(trial_folder_name(t));
  EXPECT_EQ(exp2_folders.size(), exp2.size());
  EXPECT_EQ(trial_folder_name(exp2.front()), "P1-asphalt-1-paper-paper-path");
}

TEST(ExperimentPlan, AnExp2LineCarriesItsSpeedExactlyAndEveryOptionOfTheTrial) {
  ExperimentOptions o;
  o.name = "exp2";
  o.methods = {"paper-calibrated"};
  o.methods_given = true;
  o.duration_s = 2.5;
  o.world = "ideal";
  o.baseline_file = "my offset.yaml";
  const auto plan = plan_experiment(o);
  ASSERT_FALSE(plan.empty());
  const PlannedTrial& t = plan.front();
  // P1's first Experiment 2 speed (Table I, sim::paper_subjects()).
  const double v = sim::paper_subjects().front().speeds_exp2_mps[0];
  ASSERT_EQ(t.trial.speed_mps, v);
  const std::string line = sim_command_line("/opt/cf/canefollow", o, t, "out");
  EXPECT_EQ(line, fmt::format("/opt/cf/canefollow sim --scenario paper-path --subject P1 --ground "
                              "asphalt --seed 1 --method paper-calibrated --sensing geometric "
                              "--world ideal --speed {} --duration 2.5 --baseline-file 'my "
                              "offset.yaml' --no-mcap --quiet --no-figures --out "
                              "out/P1-asphalt-1-paper-calibrated-paper-path",
                              v));
  // The speed's text reads back as the same double: the planned trial walks at the same speed.
  const std::string speed_text = fmt::format("{}", v);
  EXPECT_EQ(std::stod(speed_text), v);
}

TEST(ExperimentPlan, ARobotFileThatSetsTheCalfRadiusIsObeyedAsSimObeysIt) {
  // sim_command.cpp: the subject's calf radius and ankle height unless the file sets them; the
  // planned trial must be the one its `sim` line runs.
  const std::filesystem::path file =
      std::filesystem::path(CANEFOLLOW_TEST_TMP) / ("calf-" + std::to_string(::getpid()) + ".yaml");
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file) << "person:\n  calf_radius_m: 0.05\n";
  ExperimentOptions o;
  o.name = "test2";
  const auto defaults = plan_experiment(o);
  o.config_path = file.string();
  const auto with_file = plan_experiment(o);
  std::filesystem::remove(file);
  ASSERT_FALSE(defaults.empty());
  ASSERT_FALSE(with_file.empty());
  EXPECT_TRUE(defaults.front().trial.calf_radius_from_subject);
  EXPECT_FALSE(with_file.front().trial.calf_radius_from_subject);
  EXPECT_TRUE(with_file.front().trial.ankle_from_subject);
}

TEST(ExperimentPlan, ShellQuoteLeavesPlainWordsAndQuotesTheRest) {
  EXPECT_EQ(shell_quote("family:turn:dir=toward:a=90"), "family:turn:dir=toward:a=90");
  EXPECT_EQ(shell_quote("a b"), "'a b'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(shell_quote(""), "''");
  EXPECT_EQ(shell_quote("$HOME"), "'$HOME'");
}

TEST(ExperimentResults, RowsFromASummaryAndEveryMissingOrWrongKeyNamed) {
  TrialResult r;
  r.scenario = "paper-path";
  r.subject = "P1";
  r.ground = "asphalt";
  r.method = "improved";
  r.seed = 3;
  r.segments.push_back({"turn", {}});
  const json summary = json::parse(summary_json(r));
  CollectedTrial c;
  c.planned.trial_index = 3;
  rows_from_summary(summary, c);
  // 3 kinds x (overall + 1 segment) + the estimation row.
  EXPECT_EQ(std::count(c.rows.begin(), c.rows.end(), '\n'), 7);
  EXPECT_EQ(c.rows.rfind("3,improved,paper-path,P1,asphalt,3,", 0), 0u) << c.rows;

  json no_rate = summary;
  no_rate["detection"].erase("left_leg_rate");
  EXPECT_EQ(rows_error(no_rate), "/detection/left_leg_rate: missing");
  json text_seed = summary;
  text_seed["seed"] = "three";
  EXPECT_EQ(rows_error(text_seed), "/seed: '\"three\"' is not a whole number >= 0");
  json bad_segment = summary;
  bad_segment["segments"][0]["tracking_self"]["xy_mean_m"] = true;
  EXPECT_EQ(rows_error(bad_segment), "/segments/0/tracking_self/xy_mean_m: 'true' is not a number");
}

TEST(ExperimentResults, ASummaryThatIsCutShortOrAnotherTrialsIsRefusedNamingTheFile) {
  const std::filesystem::path dir = std::filesystem::path(CANEFOLLOW_TEST_TMP) /
                                    ("experiment_results-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  TrialResult r;
  r.subject = "P2";
  r.ground = "brick";
  r.method = "paper";
  r.seed = 1;
  const std::string text = summary_json(r);
  PlannedTrial planned;
  planned.method = "paper";
  planned.trial.subject = "P2";
  planned.trial.ground = "brick";
  planned.trial.seed = 1;
  const std::filesystem::path file = dir / "summary.json";
  std::ofstream(file) << text;
  EXPECT_NO_THROW(read_trial_summary(file, planned));
  auto error = [&](const PlannedTrial& t) {
    try {
      read_trial_summary(file, t);
    } catch (const SummaryError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  PlannedTrial other = planned;
  other.trial.subject = "P5";
  EXPECT_THAT(error(other),
              HasSubstr(file.string() + ": /subject: 'P2', the plan's trial has 'P5'"));
  std::ofstream(file) << text.substr(0, text.size() / 2);
  EXPECT_EQ(error(planned), file.string() + ": not JSON (a trial cut off while writing it?)");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace canefollow
