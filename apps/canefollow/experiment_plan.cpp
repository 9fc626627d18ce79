#include "experiment_plan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <string_view>
#include <system_error>

#include "canefollow/sim/scenario_family.hpp"
#include "canefollow/sim/subject.hpp"
#include "commands.hpp"
#include "paper_calibration.hpp"

namespace canefollow {

namespace {

/// A list option's items without the empty ones (`--methods ''` gives one empty item).
std::vector<std::string> nonempty(const std::vector<std::string>& items) {
  std::vector<std::string> out;
  for (const std::string& s : items)
    if (!s.empty()) out.push_back(s);
  return out;
}

/// A list option as it was given, for messages.
std::string joined(const std::vector<std::string>& items) {
  return fmt::format("{}", fmt::join(items, ","));
}

// transients (docs/transients.md): every family point of the chosen sets over the set's
// subjects and seeds, on asphalt; `--families`, `--subjects`, `--seeds` pick subsets. A
// subject the simulator does not know (an impaired-gait preset not built yet) is skipped
// with one line on stderr.
template <typename Add>
void plan_transients(const ExperimentOptions& o, Add&& add) {
  std::vector<sim::TransientSet> sets;
  if (o.set == "tuning" || o.set == "both") sets.push_back(sim::TransientSet::kTuning);
  if (o.set == "heldout" || o.set == "both") sets.push_back(sim::TransientSet::kHeldOut);
  if (sets.empty())
    throw UsageError(
        fmt::format("--set: '{}' is not a set; allowed: tuning, heldout, both", o.set));
  const auto families = nonempty(o.families);
  const auto subjects = nonempty(o.subjects);
  std::vector<std::uint64_t> seeds;
  for (const auto& text : nonempty(o.seeds)) {
    std::size_t used = 0;
    unsigned long long v = 0;
    try {
      v = std::stoull(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != text.size())
      throw UsageError(
          fmt::format("--seeds: '{}' is not a seed; allowed: whole numbers, e.g. "
                      "1,2,3 (tuning) or 101,102,103 (held-out)",
                      text));
    seeds.push_back(v);
  }
  auto chosen = [](const auto& list, const auto& v) {
    return list.empty() || std::find(list.begin(), list.end(), v) != list.end();
  };
  std::string known;
  for (const auto& f : sim::scenario_families()) known += (known.empty() ? "" : ", ") + f.name;
  for (const auto& f : families)
    if (std::none_of(sim::scenario_families().begin(), sim::scenario_families().end(),
                     [&](const sim::FamilyInfo& i) { return i.name == f; }))
      throw UsageError(fmt::format("--families: '{}' is not a family; allowed: {}", f, known));
  std::size_t planned = 0;
  for (sim::TransientSet set : sets) {
    std::vector<std::string> set_subjects;
    for (const auto& subject : sim::transient_subjects(set)) {
      if (!chosen(subjects, subject)) continue;
      try {
        static_cast<void>(sim::subject_by_name(subject));
        set_subjects.push_back(subject);
      } catch (const std::exception&) {
        fmt::print(stderr, "transients: subject {} ({} set) is not in the simulator: skipped\n",
                   subject, sim::transient_set_name(set));
      }
    }
    const std::vector<std::uint64_t>& set_seeds = sim::transient_seeds(set);
    for (const auto& scenario : sim::transient_scenarios(set)) {
      if (!chosen(families, sim::family_of(scenario))) continue;
      for (const auto& subject : set_subjects)
        for (std::uint64_t seed : set_seeds) {
          if (!chosen(seeds, seed)) continue;
          // Numbered by seed: the two sets' trials keep apart (--keep-logs folders).
          add(scenario, subject, "asphalt", seed, static_cast<int>(seed), 0.0);
          ++planned;
        }
    }
  }
  if (planned == 0)
    throw UsageError(fmt::format(
        "transients: --set {} --families '{}' --subjects '{}' --seeds '{}' selects no trial "
        "(subjects: tuning P1, P2, P4, I1, held-out P3, P5, P6, I2, I3; seeds: tuning 1, 2, 3, "
        "held-out 101, 102, 103)",
        o.set, joined(o.families), joined(o.subjects), joined(o.seeds)));
}

}  // namespace

std::vector<PlannedTrial> plan_experiment(const ExperimentOptions& o) {
  std::vector<PlannedTrial> jobs;
  // The calibrated paper baseline is a following method: the walking experiments report the
  // paper's method as published and calibrated beside the project's; the bench tests, which
  // do not follow anybody, the two; the calibration runs the paper's method alone.
  const bool calibrating = o.name == "calibrate-baseline";
  if (calibrating && o.methods_given && nonempty(o.methods) != std::vector<std::string>{"paper"})
    throw UsageError(
        fmt::format("--methods: '{}' is not allowed with calibrate-baseline; allowed: paper",
                    joined(o.methods)));
  const bool bench = o.name.rfind("test", 0) == 0;
  using List = std::vector<std::string>;
  const List methods = calibrating       ? List{"paper"}
                       : o.methods_given ? nonempty(o.methods)
                       : bench           ? List{"paper", "improved"}
                                         : List{"paper", kPaperCalibrated, "improved"};
  if (methods.empty()) {
    throw UsageError(
        fmt::format("--methods: '{}' names no method; allowed: paper, paper-calibrated, improved, "
                    "comma-separated",
                    joined(o.methods)));
  }
  for (const auto& m : methods)
    if (m != "paper" && m != kPaperCalibrated && m != "improved")
      throw UsageError(fmt::format(
          "--methods: '{}' is not a method; allowed: paper, paper-calibrated, improved", m));
  auto add = [&](const std::string& scenario, const std::string& subject, const std::string& ground,
                 std::uint64_t seed, int index, double speed) {
    for (const auto& m : methods) {
      PlannedTrial j;
      j.method = m;
      j.trial.scenario = scenario;
      j.trial.subject = subject;
      j.trial.ground = ground;
      j.trial.seed = seed;
      j.trial.sensing = o.sensing;
      j.trial.world = o.world;
      j.trial.duration_s = o.duration_s;
      j.trial.speed_mps = speed;
      j.trial.quiet = true;
      j.trial.figures = false;
      // As `sim` does: the subject's calf radius and ankle height unless the robot file sets
      // them (spec/simulation.md), so that a planned `sim` line runs the same trial.
      j.trial.calf_radius_from_subject =
          o.config_path.empty() || !file_sets_person_key(o.config_path, "calf_radius_m");
      j.trial.ankle_from_subject =
          o.config_path.empty() || !file_sets_person_key(o.config_path, "ankle_below_tag_m");
      j.trial_index = index;
      jobs.push_back(j);
    }
  };
  if (o.name == "exp1") {
    for (const auto& s : sim::paper_subjects())
      for (const char* g : {"asphalt", "brick"})
        for (int k = 1; k <= o.trials; ++k)
          add("paper-path", s.name, g, static_cast<std::uint64_t>(k), k, 0.0);
  } else if (o.name == "exp2") {
    for (const auto& s : sim::paper_subjects()) {
      if (!s.has_exp2) continue;
      for (int k = 0; k < 7; ++k)
        add("paper-path", s.name, "asphalt", static_cast<std::uint64_t>(k + 1), k + 1,
            s.speeds_exp2_mps[static_cast<std::size_t>(k)]);
    }
  } else if (o.name == "test1") {
    add("bench-velocity", "P1", "asphalt", 1, 1, 0.0);
  } else if (o.name == "test2") {
    add("bench-tag", "P1", "asphalt", 1, 1, 0.0);
  } else if (o.name == "test3") {
    for (int k = 1; k <= 5; ++k)
      add("bench-detect", "P1", "asphalt", static_cast<std::uint64_t>(k), k, 0.0);
  } else if (calibrating) {
    // The tuning set's steady walks (paper_calibration.hpp), numbered by seed.
    for (const TrialOptions& t : calibration_trials())
      add(t.scenario, t.subject, t.ground, t.seed, static_cast<int>(t.seed), 0.0);
  } else if (o.name == "transients") {
    plan_transients(o, add);
  } else {
    throw UsageError(fmt::format(
        "experiment: '{}' is not an experiment; allowed: exp1, exp2, test1, test2, test3, "
        "transients, calibrate-baseline",
        o.name));
  }
  return jobs;
}

std::string trial_folder_name(const PlannedTrial& t) {
  return fmt::format("{}-{}-{}-{}-{}", t.trial.subject, t.trial.ground, t.trial_index, t.method,
                     t.trial.scenario);
}

std::string shell_quote(const std::string& text) {
  const bool safe = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           std::string_view("-_./:=,+@%").find(c) != std::string_view::npos;
  });
  if (safe) return text;
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string sim_command_line(const std::string& program, const ExperimentOptions& o,
                             const PlannedTrial& t, const std::filesystem::path& out) {
  const TrialOptions& tr = t.trial;
  std::string line = fmt::format(
      "{} sim --scenario {} --subject {} --ground {} --seed {} --method {} --sensing {} --world "
      "{}",
      shell_quote(program), shell_quote(tr.scenario), shell_quote(tr.subject),
      shell_quote(tr.ground), tr.seed, shell_quote(t.method), shell_quote(tr.sensing),
      shell_quote(tr.world));
  // "{}" writes the shortest text that reads back as the same double.
  if (tr.speed_mps > 0.0) line += fmt::format(" --speed {}", tr.speed_mps);
  if (tr.duration_s > 0.0) line += fmt::format(" --duration {}", tr.duration_s);
  if (!o.config_path.empty()) line += " --config " + shell_quote(o.config_path);
  if (t.method == kPaperCalibrated && !o.baseline_file.empty())
    line += " --baseline-file " + shell_quote(o.baseline_file);
  if (!o.mcap) line += " --no-mcap";
  line += " --quiet --no-figures --out " + shell_quote((out / trial_folder_name(t)).string());
  return line;
}

std::string this_program_path() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("canefollow") : exe.string();
}

}  // namespace canefollow
