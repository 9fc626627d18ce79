#pragma once
// The subcommands of `canefollow` (spec/interfaces.md). Each add_*_command registers its
// options and a callback that runs the command and sets `exit_code`.
#include <CLI/CLI.hpp>
#include <csignal>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "canefollow/sim/scenario.hpp"

namespace canefollow {

/// Set by SIGINT / SIGTERM; long runs stop at the next tick and close their outputs.
extern volatile std::sig_atomic_t g_stop_requested;

/// Bad input from the command line (exit status 2), one line naming the option, the value and
/// what is allowed.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The longest trial, s (--duration): the longest scenario time (docs/scenarios.md).
inline constexpr double kMaxDurationS = sim::kMaxScenarioTimeS;
/// --duration's check: a number of seconds in (0, kMaxDurationS], the message naming the value.
CLI::Validator duration_check();
/// --speed's check: a speed in (0, sim::kMaxWalkSpeedMps] (the scenario files' limit on
/// speeds), the message naming the value.
CLI::Validator speed_check();
/// Does the robot file at `path` set person.<key> itself? Otherwise the simulated subject's
/// calf radius and ankle height are what the robot is told (spec/simulation.md: "by default the
/// subject's"); `sim` and `experiment` both ask.
bool file_sets_person_key(const std::string& path, const char* key);
/// --out's folder, created (with its parents) before anything runs; a folder that cannot be
/// made is bad input (UsageError naming --out, the path and why).
void create_out_dir(const std::filesystem::path& dir);

void add_sim_command(CLI::App& app, int& exit_code);
/// The robot configuration from `path` (or the built-in default when empty), with `method`
/// (paper | improved, empty: the file's) applied and validated.
struct Config;
Config load_config_with_method(const std::string& path, const std::string& method);
/// Runs tools/plot_trial.py on a trial folder; returns its exit status.
int run_figures(const std::filesystem::path& dir, bool quiet);

void add_experiment_command(CLI::App& app, int& exit_code);
void add_run_command(CLI::App& app, int& exit_code);
void add_cameras_command(CLI::App& app, int& exit_code);
void add_replay_command(CLI::App& app, int& exit_code);
void add_calibrate_command(CLI::App& app, int& exit_code);

}  // namespace canefollow
