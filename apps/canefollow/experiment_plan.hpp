#pragma once
// The trials of `canefollow experiment NAME` (docs/experiments.md): which trials an experiment
// runs, where each writes its folder, and the `canefollow sim` command line that runs one
// trial on its own (`experiment NAME --plan`, for GNU parallel or a cluster).
#include <filesystem>
#include <string>
#include <vector>

#include "sim_trial.hpp"

namespace canefollow {

struct ExperimentOptions {
  std::string name;
  std::string config_path;
  // --methods a,b (CLI11 splits the list at the commas).
  std::vector<std::string> methods;
  bool methods_given = false;  // --methods on the command line; else the experiment's default
  std::string baseline_file;   // empty: paper_calibration_path()
  std::string out;
  std::string sensing = "geometric";
  std::string world = "realistic";  // --world: realistic | ideal (TrialOptions::world)
  int jobs = 0;
  int trials = 2;
  // transients: which set of docs/transients.md, and optional subsets of it (comma-separated
  // families, subjects, seeds, split by CLI11; empty: all of the set's).
  std::string set = "both";
  std::vector<std::string> families, subjects, seeds;
  double duration_s = 0.0;
  bool quiet = false;
  bool no_figures = false;
  bool keep_logs = false;
  bool mcap = false;    // run.mcap in every trial's folder (implies the folders)
  bool plan = false;    // --plan: print the trials' `sim` command lines, run nothing
  std::string program;  // --program: the program in the planned lines (empty: this one's path)
  std::string collect;  // --collect DIR: the trials' summary.json files into DIR/results.csv
};

/// One trial of an experiment: its method (paper | paper-calibrated | improved), the trial's
/// options (the method's target offset not yet applied) and its index within the subject and
/// ground (Experiment 2: the speed's index 1..7; the transients: the seed).
struct PlannedTrial {
  std::string method;
  TrialOptions trial;
  int trial_index = 0;
};

/// The experiment's trials in results.csv's order. UsageError (one line naming the option,
/// the value and what is allowed) for an unknown experiment, method, set, family or seed, or a
/// subset that selects no trial.
std::vector<PlannedTrial> plan_experiment(const ExperimentOptions& o);

/// The trial's folder under the experiment's output folder: SUBJECT-GROUND-INDEX-METHOD-SCENARIO
/// (`--keep-logs`, and the folders the planned command lines write).
std::string trial_folder_name(const PlannedTrial& t);

/// `text` as one word of a POSIX shell: as it is when it has only safe characters, else in
/// single quotes.
std::string shell_quote(const std::string& text);

/// The `canefollow sim` command line that runs `t` as `experiment` runs it in process and
/// writes its folder, trial_folder_name(t), under `out`: the same scenario, subject, ground,
/// seed, speed, method (and --baseline-file), sensing, world, duration and --config, no figures,
/// run.mcap only with --mcap.
std::string sim_command_line(const std::string& program, const ExperimentOptions& o,
                             const PlannedTrial& t, const std::filesystem::path& out);

/// This program's absolute path (/proc/self/exe), "canefollow" when it cannot be read.
std::string this_program_path();

}  // namespace canefollow
