#pragma once
// `canefollow detect IMAGE... [--family F] [--decimate X] [--refine-edges on|off] [--json]`
// (spec/interfaces.md): runs the tag detector on image files and prints each detection.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

namespace canefollow {

struct DetectOptions {
  std::vector<std::string> images;
  std::string family = "tag36h11";
  double decimate = 1.0;
  std::string refine_edges = "on";  // on | off
  bool json = false;
};

/// Runs the detector on every image it can read and prints the detections to `out` (a table,
/// or with json the JSON array of spec/interfaces.md). Each unreadable image is named on
/// `err` and makes the result 2; otherwise 0. Throws UsageError (commands.hpp) for an unknown
/// family or an out-of-range value, before reading any image.
int run_detect(const DetectOptions& options, std::FILE* out, std::FILE* err);

/// Registers the `detect` subcommand; its callback runs run_detect and sets exit_code.
void add_detect_command(CLI::App& app, int& exit_code);

}  // namespace canefollow
