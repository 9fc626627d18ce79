// `canefollow experiment NAME`: the paper's tests and experiments as batches of simulated
// trials (spec/system.md section 7), both methods on the same worlds, with statistics.
//   exp1   Experiment 1: P1..P6, asphalt and brick, two trials each, paper-path
//   exp2   Experiment 2: P1, P3, P6 at their seven Table I speeds, paper-path
//   test1  Test 1: bench-velocity (the base alone follows sinusoidal velocity profiles)
//   test2  Test 2: bench-tag (a fixed tag carried past the robot)
//   test3  Test 3: bench-detect (the person on a treadmill before the standing robot)
//   transients  the scenario families of docs/transients.md over its tuning and held-out sets
// The trials run as threads of this process, or, with --plan, are printed as one `canefollow
// sim` command line each (GNU parallel, a cluster; docs/experiments.md) and gathered again by
// --collect. Either way the batch writes results.csv (one row per trial and segment, from each
// trial's summary) and runs the analysis (tools/analyze_experiment.py: tables, RM ANOVA,
// regressions, figures).
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <thread>

#include "commands.hpp"
#include "experiment_plan.hpp"
#include "experiment_results.hpp"
#include "paper_calibration.hpp"
#include "sim_trial.hpp"
#include "trial_output.hpp"

namespace canefollow {

namespace {

std::string describe(const PlannedTrial& t) {
  return fmt::format("{} {} {} trial {} {}", t.trial.scenario, t.trial.subject, t.trial.ground,
                     t.trial_index, t.method);
}

/// --plan: one `canefollow sim` line per trial on stdout, each writing its folder under --out.
void print_plan(const ExperimentOptions& o, const std::vector<PlannedTrial>& trials) {
  if (o.out.empty())
    throw UsageError(
        "--out: missing; --plan needs the folder the planned trials write under (then "
        "`--collect` that folder)");
  const std::string program = o.program.empty() ? this_program_path() : o.program;
  for (const PlannedTrial& t : trials) fmt::print("{}\n", sim_command_line(program, o, t, o.out));
  if (!o.quiet)
    fmt::print(stderr,
               "canefollow: {} trials planned under {}; after running them: canefollow experiment "
               "{} (the same options) --collect {}\n",
               trials.size(), o.out, o.name, o.out);
}

/// --collect DIR: every planned trial's DIR/FOLDER/summary.json, or why it is missing.
void collect_trials(const std::filesystem::path& dir, std::vector<CollectedTrial>& trials) {
  for (CollectedTrial& c : trials) {
    const std::filesystem::path file = dir / trial_folder_name(c.planned) / "summary.json";
    std::error_code ec;
    if (!std::filesystem::exists(file, ec)) {
      c.error = fmt::format("{}: missing (the trial did not run or did not finish)", file.string());
      continue;
    }
    try {
      rows_from_summary(read_trial_summary(file, c.planned), c);
    } catch (const SummaryError& e) {
      const std::string what = e.what();
      c.error = what.rfind(file.string(), 0) == 0 ? what : file.string() + ": " + what;
    }
  }
}

/// Runs the trials in this process, `jobs` at once.
void run_trials(const ExperimentOptions& o, const std::filesystem::path& dir,
                std::vector<CollectedTrial>& trials) {
  const Config paper = load_config_with_method(o.config_path, "paper");
  const Config improved = load_config_with_method(o.config_path, "improved");
  const std::filesystem::path baseline_file =
      o.baseline_file.empty() ? paper_calibration_path() : std::filesystem::path(o.baseline_file);
  for (CollectedTrial& c : trials) {
    TrialOptions& t = c.planned.trial;
    // paper-calibrated: the paper's method, its control target moved by the file's constant.
    if (c.planned.method == kPaperCalibrated) {
      t.target_offset = load_paper_calibration(baseline_file);
      t.method_label = c.planned.method;
    }
    t.mcap = o.mcap;
    if (o.keep_logs || o.mcap) t.out_dir = dir / trial_folder_name(c.planned);
  }
  const unsigned n_threads = o.jobs > 0 ? static_cast<unsigned>(o.jobs)
                                        : std::max(1u, std::thread::hardware_concurrency());
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex print_mutex;
  auto worker = [&]() {
    for (;;) {
      const std::size_t i = next++;
      if (i >= trials.size() || g_stop_requested != 0) return;
      CollectedTrial& c = trials[i];
      try {
        const PlannedTrial& p = c.planned;
        const TrialResult r = run_trial(p.method == "improved" ? improved : paper, p.trial);
        // The same text as the trial's summary.json: --collect reads the same numbers.
        rows_from_summary(nlohmann::json::parse(summary_json(r)), c);
      } catch (const std::exception& e) {
        c.error = e.what();
      }
      const std::size_t k = ++done;
      if (!o.quiet) {
        std::lock_guard<std::mutex> lock(print_mutex);
        fmt::print(stderr, "  [{}/{}] {}: {}\n", k, trials.size(), describe(c.planned),
                   c.error.empty() ? c.progress : "failed: " + c.error);
      }
    }
  };
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < n_threads; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  // Trials never started (Ctrl-C) are no failures of their own.
  for (CollectedTrial& c : trials)
    if (c.rows.empty() && c.error.empty()) c.error = "not run (stopped)";
}

/// results.csv, the calibrated baseline (calibrate-baseline), the analysis; the exit code.
int finish(const ExperimentOptions& o, const std::filesystem::path& dir,
           const std::vector<CollectedTrial>& trials, bool collected) {
  write_results_csv(dir / "results.csv", trials);
  std::size_t failures = 0;
  for (const CollectedTrial& c : trials) failures += c.error.empty() ? 0 : 1;
  if (collected && failures > 0) {
    // Every trial that is there is in results.csv; the others are named, to be run again.
    fmt::print(stderr, "canefollow: {} of {} trials have no usable summary.json:\n", failures,
               trials.size());
    for (const CollectedTrial& c : trials)
      if (!c.error.empty()) fmt::print(stderr, "  {}\n", c.error);
  }
  if (o.name == "calibrate-baseline") {
    const std::filesystem::path baseline_file =
        o.baseline_file.empty() ? paper_calibration_path() : std::filesystem::path(o.baseline_file);
    // Every trial of the tuning set, or no file: a partial set is another baseline.
    if (failures > 0 || g_stop_requested != 0) {
      fmt::print(stderr, "canefollow: {} of {} calibration trials failed: {} left as it was\n",
                 failures, trials.size(), baseline_file.string());
      return g_stop_requested != 0 ? 130 : 1;
    }
    const Config paper = load_config_with_method(o.config_path, "paper");
    std::vector<ErrorStats> tracking;
    for (const CollectedTrial& c : trials) tracking.push_back(c.tracking);
    const PooledSignedMean m = pooled_signed_mean(tracking);
    const TargetConfig offset = target_offset_from(m, paper.side_sign());
    write_text_file(baseline_file, paper_calibration_yaml(offset, m, o.world));
    fmt::print(
        "  paper-calibrated target offset over {} trials ({} ticks): x {:+.2f} cm, y {:+.2f} "
        "cm, theta {:+.3f} deg\n  (control.target x {:.4f} m, y {:.4f} m, theta {:.3f} deg)\n"
        "  written to {}\n",
        m.trials, m.samples, 100 * offset.x_m, 100 * offset.y_m, offset.theta_deg,
        paper.control.target.x_m + offset.x_m, paper.control.target.y_m + offset.y_m,
        paper.control.target.theta_deg + offset.theta_deg, baseline_file.string());
  }
  const std::string script = (tools_dir() / "analyze_experiment.py").string();
  const std::string cmdline = fmt::format("/usr/bin/python3 '{}' '{}' {}", script, dir.string(),
                                          o.no_figures ? "--no-figures" : "");
  const int rc = std::system(cmdline.c_str());
  if (rc != 0) fmt::print(stderr, "canefollow: warning: the analysis script failed ({})\n", rc);
  fmt::print("\n  results: {}\n", std::filesystem::absolute(dir / "results.csv").string());
  return g_stop_requested != 0 ? 130 : (failures > 0 ? 1 : 0);
}

}  // namespace

void add_experiment_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ExperimentOptions>();
  CLI::App* cmd =
      app.add_subcommand("experiment",
                         "The paper's tests and experiments as batches of simulated trials (exp1, "
                         "exp2, test1, test2, test3) and the transients, both methods, with "
                         "statistics");
  cmd->add_option("name", o->name,
                  "exp1 | exp2 | test1 | test2 | test3 | transients | calibrate-baseline")
      ->required();
  cmd->add_option("--config", o->config_path, "Robot configuration (YAML)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--methods", o->methods,
                  "Comma-separated: paper, paper-calibrated, improved (default: all three; "
                  "paper,improved for test1-3)")
      ->delimiter(',')
      ->allow_extra_args(false);
  cmd->add_option("--baseline-file", o->baseline_file,
                  "The paper-calibrated target offset: read by paper-calibrated, written by "
                  "calibrate-baseline (default: config/paper-calibrated.yaml)");
  cmd->add_option("--sensing", o->sensing, "geometric | image")
      ->check(CLI::IsMember({"geometric", "image"}))
      ->capture_default_str();
  cmd->add_option("--world", o->world, "realistic (the scenarios' world sections) | ideal")
      ->check(CLI::IsMember({"realistic", "ideal"}))
      ->capture_default_str();
  cmd->add_option("--trials", o->trials, "Trials per subject and ground (exp1)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--set", o->set, "transients: tuning | heldout | both (docs/transients.md)")
      ->check(CLI::IsMember({"tuning", "heldout", "both"}))
      ->capture_default_str();
  cmd->add_option("--families", o->families,
                  "transients: only these families, comma-separated (default: all)")
      ->delimiter(',')
      ->allow_extra_args(false);
  cmd->add_option("--subjects", o->subjects,
                  "transients: only these of the set's subjects, comma-separated")
      ->delimiter(',')
      ->allow_extra_args(false);
  cmd->add_option("--seeds", o->seeds, "transients: only these of the set's seeds, comma-separated")
      ->delimiter(',')
      ->allow_extra_args(false);
  cmd->add_option("--duration", o->duration_s, "Cut every trial short (s, at most 24 h)")
      ->check(duration_check());
  cmd->add_option("--jobs", o->jobs, "Trials run at once (default: the number of cores)")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--out", o->out, "Output folder (default: a new folder under runs/)");
  cmd->add_flag("--keep-logs", o->keep_logs, "Write every trial's output folder too");
  cmd->add_flag("--mcap", o->mcap, "Write run.mcap in every trial's folder (implies --keep-logs)");
  cmd->add_flag("--plan", o->plan,
                "Run nothing: print one `canefollow sim` command line per trial, each writing "
                "its folder under --out (docs/experiments.md: GNU parallel, Slurm)");
  cmd->add_option("--program", o->program,
                  "With --plan: the program the lines run (default: this program's path)");
  cmd->add_option("--collect", o->collect,
                  "Run nothing: read the planned trials' DIR/*/summary.json (the same options "
                  "as --plan) into DIR/results.csv and analyse it");
  cmd->add_flag("--quiet", o->quiet, "No progress");
  cmd->add_flag("--no-figures", o->no_figures, "Skip the analysis figures");
  cmd->callback([o, cmd, &exit_code]() {
    o->methods_given = cmd->count("--methods") > 0;
    if (!o->program.empty() && !o->plan)
      throw UsageError(fmt::format("--program: '{}' is allowed with --plan only", o->program));
    if (!o->collect.empty() && o->plan)
      throw UsageError(fmt::format(
          "--collect: '{}' is not allowed with --plan (plan, run the lines, then collect)",
          o->collect));
    if (!o->collect.empty() && !o->out.empty())
      throw UsageError(fmt::format(
          "--out: '{}' is not allowed with --collect (results.csv goes into the collected "
          "folder, '{}')",
          o->out, o->collect));
    std::vector<CollectedTrial> trials;
    for (PlannedTrial& p : plan_experiment(*o)) {
      trials.emplace_back();
      trials.back().planned = std::move(p);
    }
    if (o->plan) {
      std::vector<PlannedTrial> planned;
      for (const CollectedTrial& c : trials) planned.push_back(c.planned);
      print_plan(*o, planned);
      exit_code = 0;
      return;
    }
    if (!o->collect.empty()) {
      const std::filesystem::path dir(o->collect);
      std::error_code ec;
      if (!std::filesystem::is_directory(dir, ec))
        throw UsageError(fmt::format("--collect: '{}' is not a folder", o->collect));
      collect_trials(dir, trials);
      exit_code = finish(*o, dir, trials, /*collected=*/true);
      return;
    }
    const std::filesystem::path dir = o->out.empty() ? new_run_dir("runs", "experiment-" + o->name)
                                                     : std::filesystem::path(o->out);
    create_out_dir(dir);
    run_trials(*o, dir, trials);
    exit_code = finish(*o, dir, trials, /*collected=*/false);
  });
}

}  // namespace canefollow
