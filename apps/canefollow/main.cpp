// canefollow: one executable with subcommands (spec/interfaces.md).
//   sim         closed-loop simulated trial
//   detect      the tag detector on image files
//   experiment  the paper's tests and experiments as batches of trials
//   run         the real robot
//   replay      perception and fusion again over a recorded trial
//   calibrate   camera intrinsics (ChArUco) and mounts (a tag board on the floor)
// Exit status: 0 done; 2 bad input (one line naming the option or key, the value and what is
// allowed); 1 a failure while running (also a write that failed, standard output included);
// 130 after Ctrl-C, SIGTERM or SIGHUP.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string_view>

#include "canefollow/config/config_yaml.hpp"
#include "canefollow/runtime/resident_memory.hpp"
#include "canefollow/sim/scenario.hpp"
#include "commands.hpp"
#include "detect_command.hpp"

namespace {

void on_signal(int) {
  canefollow::g_stop_requested = 1;
}

/// What was printed reaches standard output's file only when it is flushed: a failure there (a
/// full disk, an I/O error) fails the command (exit 1, or the status it already has), with
/// one line on stderr.
int with_stdout_flushed(int exit_code) {
  if (std::fflush(stdout) == 0 && std::ferror(stdout) == 0) return exit_code;
  fmt::print(stderr, "canefollow: error: cannot write the standard output: {}\n",
             std::strerror(errno));
  return exit_code != 0 ? exit_code : 1;
}

}  // namespace

int main(int argc, char** argv) {
  // Freed memory stays in the process (runtime/resident_memory.hpp): the image path's
  // per-frame buffers are reused instead of faulted in afresh every frame.
  // CANEFOLLOW_MALLOC_DEFAULTS=1 keeps glibc's defaults (for measuring the difference).
  const char* malloc_defaults = std::getenv("CANEFOLLOW_MALLOC_DEFAULTS");
  if (malloc_defaults == nullptr || std::string_view(malloc_defaults) != "1")
    (void)canefollow::keep_heap_resident();
  // A hang-up (the terminal or ssh session closed) stops like SIGTERM: the loop ends at the
  // next tick and the output folder is closed with its summary.
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);

  CLI::App app{"canefollow: close-range human following for a cane-type Mecanum robot"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Show the help of every subcommand");
  int exit_code = 0;
  canefollow::add_sim_command(app, exit_code);
  canefollow::add_detect_command(app, exit_code);
  canefollow::add_experiment_command(app, exit_code);
  canefollow::add_run_command(app, exit_code);
  canefollow::add_cameras_command(app, exit_code);
  canefollow::add_replay_command(app, exit_code);
  canefollow::add_calibrate_command(app, exit_code);

  // CLI11 says only "A subcommand is required" for a word that is none: name it.
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      fmt::print(stderr, "canefollow: '{}' is not a subcommand; allowed: {}\n", argv[1], names);
      return 2;
    }
  }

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
  if (canefollow::g_stop_requested != 0 && exit_code == 0) exit_code = 130;
  return with_stdout_flushed(exit_code);
}
