// `canefollow sim`: one closed-loop simulated trial (spec/interfaces.md).
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>

#include "canefollow/config/config_yaml.hpp"
#include "canefollow/sim/subject.hpp"
#include "commands.hpp"
#include "paper_calibration.hpp"
#include "sim_trial.hpp"
#include "trial_output.hpp"

namespace canefollow {

volatile std::sig_atomic_t g_stop_requested = 0;

namespace {

struct SimCliOptions {
  std::string config_path;
  std::string method;
  TrialOptions trial;
  std::string out;
  std::string seed = "1";
  std::string baseline_file;  // --baseline-file (paper-calibrated); empty: paper_calibration_path()
  bool json = false;
  bool print_config = false;
  bool no_figures = false;
  bool no_mcap = false;
};

/// --seed: a decimal integer in [0, 2^64 - 1] (CLI11 wrapped -1 to 2^64 - 1 and saturated larger
/// values).
std::uint64_t parse_seed(const std::string& text) {
  std::uint64_t seed = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, seed);
  if (text.empty() || ec != std::errc() || ptr != end) {
    throw UsageError(fmt::format("--seed: '{}' is not allowed; allowed: an integer in [0, {}]",
                                 text, std::numeric_limits<std::uint64_t>::max()));
  }
  return seed;
}

}  // namespace

bool file_sets_person_key(const std::string& path, const char* key) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    return root["person"] && root["person"][key];
  } catch (const std::exception&) {
    return false;  // load_config has already reported a bad file
  }
}

CLI::Validator speed_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0.0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        if (ec == std::errc() && ptr == end && v > 0.0 && v <= sim::kMaxWalkSpeedMps) return "";
        return fmt::format("'{}' is not allowed; allowed: a walking speed in (0, {}] m/s", text,
                           sim::kMaxWalkSpeedMps);
      },
      "MPS");
}

CLI::Validator duration_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0.0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        if (ec == std::errc() && ptr == end && v > 0.0 && v <= kMaxDurationS) return "";
        return fmt::format("'{}' is not allowed; allowed: a number of seconds in (0, {}]", text,
                           kMaxDurationS);
      },
      "SECONDS");
}

void create_out_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    throw UsageError(
        fmt::format("--out: cannot create the folder '{}': {}", dir.string(), ec.message()));
  }
  if (!std::filesystem::is_directory(dir, ec)) {
    throw UsageError(fmt::format("--out: '{}' is not a folder", dir.string()));
  }
}

Config load_config_with_method(const std::string& path, const std::string& method) {
  Config cfg = path.empty() ? default_config() : load_config(path);
  if (!method.empty()) {
    if (method == "paper") {
      cfg.method = Method::kPaper;
    } else if (method == "improved") {
      cfg.method = Method::kImproved;
    } else {
      throw UsageError(
          fmt::format("--method: '{}' is not a method; allowed: paper, improved", method));
    }
  }
  validate(cfg);
  return cfg;
}

int run_figures(const std::filesystem::path& dir, bool quiet) {
  const std::filesystem::path script = tools_dir() / "plot_trial.py";
  const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}'{}", script.string(), dir.string(),
                                      quiet ? " 2>/dev/null" : "");
  return std::system(cmd.c_str());
}

void add_sim_command(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<SimCliOptions>();
  CLI::App* sim = app.add_subcommand(
      "sim",
      "Closed-loop simulated trial: person, four cameras, perception, fusion, control, "
      "simulated base; prints a table of results and writes an output folder");
  sim->add_option("--config", opts->config_path, "Robot configuration (YAML); defaults built in")
      ->check(CLI::ExistingFile);
  sim->add_option(
         "--scenario", opts->trial.scenario,
         "Scenario name (paper-path, straight, walk, speed-sweep, stop-and-go, sharp-turn, "
         "tags-vanish, person-stops, handle-push, bench-velocity, bench-tag, "
         "bench-detect), a scenario family (family:s-bend:r=2, family:turn:dir=toward:a=90; "
         "docs/transients.md) or a scenario YAML file")
      ->capture_default_str();
  sim->add_option("--subject", opts->trial.subject,
                  "Subject of the paper's Table I (P1..P6) or an impaired-gait preset (I1..I3)")
      ->check(CLI::IsMember(sim::subject_names()))
      ->capture_default_str();
  sim->add_option("--ground", opts->trial.ground, "Ground")
      ->check(CLI::IsMember({"asphalt", "brick"}))
      ->capture_default_str();
  sim->add_option("--method", opts->method,
                  "Overrides the config's method (default improved); paper-calibrated: the "
                  "paper's with the target offset of config/paper-calibrated.yaml")
      ->check(CLI::IsMember({"paper", "paper-calibrated", "improved"}));
  sim->add_option("--sensing", opts->trial.sensing, "Camera simulation")
      ->check(CLI::IsMember({"geometric", "image"}))
      ->capture_default_str();
  sim->add_option("--world", opts->trial.world,
                  "realistic: the scenario's world section (default: every effect on); ideal: "
                  "the robot's configuration is the truth, no effect (docs/scenarios.md)")
      ->check(CLI::IsMember({"realistic", "ideal"}))
      ->capture_default_str();
  sim->add_option("--seed", opts->seed, "Random seed of the world, in [0, 2^64 - 1]")
      ->capture_default_str();
  sim->add_option("--duration", opts->trial.duration_s, "Cut the scenario short (s, at most 24 h)")
      ->check(duration_check());
  sim->add_option("--speed", opts->trial.speed_mps,
                  "Walk at this constant speed instead of the scenario's (m/s; Experiment 2)")
      ->check(speed_check());
  sim->add_option("--baseline-file", opts->baseline_file,
                  "With --method paper-calibrated: the target offset's file (default: "
                  "config/paper-calibrated.yaml)");
  sim->add_option("--base", opts->trial.base, "sim, or serial:PATH (a microcontroller)")
      ->capture_default_str();
  sim->add_option("--out", opts->out, "Output folder (default: a new folder under runs/)");
  sim->add_flag("--json", opts->json, "Print the summary JSON on stdout instead of the table");
  sim->add_flag("--quiet", opts->trial.quiet, "No progress on stderr");
  sim->add_flag("--no-figures", opts->no_figures, "Skip the PNG figures");
  sim->add_flag("--no-mcap", opts->no_mcap, "Do not write run.mcap (docs/mcap.md)");
  sim->add_option("--record-frames", opts->trial.record_frames,
                  "With --sensing image: record the camera frames (JPEG, their times) to this "
                  "file, for `canefollow run --frames` (docs/capture.md)");
  sim->add_flag("--print-config", opts->print_config, "Print the full configuration and exit");
  sim->callback([opts, &exit_code]() {
    const bool calibrated = opts->method == kPaperCalibrated;
    const Config cfg =
        load_config_with_method(opts->config_path, calibrated ? "paper" : opts->method);
    if (opts->print_config) {
      fmt::print("{}", config_to_yaml(cfg));
      exit_code = 0;
      return;
    }
    TrialOptions t = opts->trial;
    if (!t.record_frames.empty() && t.sensing != "image")
      throw UsageError(fmt::format(
          "--record-frames: needs --sensing image (the {} cameras make no images)", t.sensing));
    if (!opts->baseline_file.empty() && !calibrated)
      throw UsageError(fmt::format(
          "--baseline-file: '{}' needs --method paper-calibrated (the only method that reads it)",
          opts->baseline_file));
    if (calibrated) {
      t.target_offset = load_paper_calibration(opts->baseline_file.empty()
                                                   ? paper_calibration_path()
                                                   : std::filesystem::path(opts->baseline_file));
      t.method_label = kPaperCalibrated;
    }
    t.seed = parse_seed(opts->seed);
    t.calf_radius_from_subject =
        opts->config_path.empty() || !file_sets_person_key(opts->config_path, "calf_radius_m");
    t.ankle_from_subject =
        opts->config_path.empty() || !file_sets_person_key(opts->config_path, "ankle_below_tag_m");
    t.out_dir = opts->out.empty()
                    ? new_run_dir(std::filesystem::path("runs"),
                                  fmt::format("{}-{}-{}-{}", t.scenario, t.subject, t.ground,
                                              calibrated                     ? kPaperCalibrated
                                              : cfg.method == Method::kPaper ? "paper"
                                                                             : "improved"))
                    : std::filesystem::path(opts->out);
    t.figures = !opts->no_figures;
    t.mcap = !opts->no_mcap;
    create_out_dir(t.out_dir);
    const TrialResult r = run_trial(cfg, t);
    if (opts->json) {
      fmt::print("{}", summary_json(r));
    } else {
      fmt::print("{}", summary_table(r));
    }
    if (t.figures) {
      if (run_figures(t.out_dir, t.quiet) != 0)
        fmt::print(stderr,
                   "canefollow: warning: the figures could not be made (python3-matplotlib?)\n");
    }
    if (!opts->json)
      fmt::print("\n  output folder: {}\n", std::filesystem::absolute(t.out_dir).string());
    exit_code = r.interrupted ? 130 : 0;
  });
}

}  // namespace canefollow
