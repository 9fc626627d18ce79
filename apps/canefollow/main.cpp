// canefollow: one executable with subcommands (spec/interfaces.md).
//   sim         closed-loop simulated trial
//   detect      the tag detector on image files
//   experiment  the paper's tests and experiments as batches of trials
//   run         the real robot
//   replay      perception and fusion again over a recorded trial
// Exit status: 0 done; 2 bad input (one line naming the option or key, the value and what is
// allowed); 1 a failure while running; 130 after Ctrl-C.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <exception>

#include "canefollow/config/config_yaml.hpp"
#include "canefollow/sim/scenario.hpp"
#include "commands.hpp"
#include "detect_command.hpp"

namespace {

void on_signal(int) {
  canefollow::g_stop_requested = 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  CLI::App app{"canefollow: close-range human following for a cane-type Mecanum robot"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Show the help of every subcommand");
  int exit_code = 0;
  canefollow::add_sim_command(app, exit_code);
  canefollow::add_detect_command(app, exit_code);
  canefollow::add_experiment_command(app, exit_code);
  canefollow::add_run_command(app, exit_code);
  canefollow::add_replay_command(app, exit_code);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "canefollow: {}\n", e.what());
    return 2;
  } catch (const canefollow::ConfigError& e) {
    fmt::print(stderr, "canefollow: {}\n", e.what());
    return 2;
  } catch (const canefollow::sim::ScenarioError& e) {
    fmt::print(stderr, "canefollow: {}\n", e.what());
    return 2;
  } catch (const canefollow::UsageError& e) {
    fmt::print(stderr, "canefollow: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "canefollow: error: {}\n", e.what());
    return 1;
  }
  if (canefollow::g_stop_requested != 0 && exit_code == 0) return 130;
  return exit_code;
}
