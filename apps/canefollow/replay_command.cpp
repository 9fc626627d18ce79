// `canefollow replay DIR`: perception and fusion again over a recorded trial.
#include <fmt/format.h>

#include "commands.hpp"

namespace canefollow {

void add_replay_command(CLI::App& app, int& exit_code) {
  auto dir = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("replay", "Runs perception and fusion again over a recorded trial");
  cmd->add_option("DIR", *dir, "A trial's output folder")->required()->check(CLI::ExistingDirectory);
  cmd->callback([dir, &exit_code]() {
    fmt::print(stderr, "canefollow replay: not implemented yet ({})\n", *dir);
    exit_code = 1;
  });
}

}  // namespace canefollow
