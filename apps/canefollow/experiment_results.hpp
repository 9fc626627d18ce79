#pragma once
// results.csv of `canefollow experiment` (docs/experiments.md), one row per trial, segment and
// kind, assembled from each trial's summary.json (spec/interfaces.md) read by key. The trials
// run in process go through their summary's text too, so `experiment NAME --collect DIR` over
// folders written by the planned `sim` lines (`--plan`) writes the same rows.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "canefollow/metrics/error_stats.hpp"
#include "experiment_plan.hpp"

namespace canefollow {

/// A summary.json that cannot be read, is no JSON, or lacks a key results.csv needs or has
/// it of another type; the message names the file (when known) and the key (a JSON pointer).
class SummaryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One trial of a batch: its rows of results.csv, or why it has none.
struct CollectedTrial {
  PlannedTrial planned;
  std::string rows;      // results.csv's lines of the trial (each ending in '\n')
  ErrorStats tracking;   // overall `tracking` (calibrate-baseline's pooled signed mean)
  std::string progress;  // one line: the headline errors (the progress report)
  std::string error;     // empty: rows hold the trial; else the failure, the file missing or bad
};

/// results.csv's first line (with its '\n').
std::string results_csv_header();

/// Fills `c.rows`, `c.tracking` and `c.progress` from the trial's summary. Throws SummaryError
/// naming the key that is missing or of the wrong type (c is left as it was).
void rows_from_summary(const nlohmann::json& summary, CollectedTrial& c);

/// The trial's summary.json at `path`, parsed and checked against its plan (subject, ground,
/// seed, method). Throws SummaryError naming the file and what is wrong with it.
nlohmann::json read_trial_summary(const std::filesystem::path& path, const PlannedTrial& t);

/// Writes results.csv: the header, then every collected trial's rows in the plan's order.
/// std::runtime_error naming the file when it cannot be written.
void write_results_csv(const std::filesystem::path& path,
                       const std::vector<CollectedTrial>& trials);

}  // namespace canefollow
