#pragma once
// summary.json of `canefollow run` (docs/timing.md, docs/capture.md): what the robot's run
// measured without ground truth: the legs' detection rates, the tracking detector's counts,
// the safety events, the loop's timing and the cameras' accounting.
#include <string>
#include <vector>

#include "canefollow/runtime/following_loop.hpp"
#include "sim_trial.hpp"  // SafetyEventRecord
#include "timing_summary.hpp"

namespace canefollow {

class TrialWriter;

struct RunSummary {
  std::string method;
  double duration_s = 0.0;  // the loop's time of its last tick
  double wall_s = 0.0;
  long left_seen = 0, right_seen = 0;  // ticks with the leg detected (of loop.ticks)
  bool detector_tracking = false;
  long full_searches = 0, skipped_frames = 0;
  std::vector<SafetyEventRecord> events;
  LoopStats loop;
  TimingSummary timing;
  std::string capture_json;  // capture.json's text: its cameras are summary.json's `capture`
};

std::string run_summary_json(const RunSummary& s);

/// The run's observer's part that summarises (RunObserver in run_command.cpp logs): the legs
/// seen, the safety events and the timing, with timing.csv's rows into `writer`.
class RunSummaryCollector {
 public:
  explicit RunSummaryCollector(std::size_t expected_ticks) : timing_(expected_ticks) {}
  void add(const TickRecord& rec, TrialWriter& writer);
  /// Fills everything but the method, wall time, detector counts and capture.
  void fill(RunSummary& s) const;

 private:
  long left_seen_ = 0, right_seen_ = 0;
  double t_last_s_ = 0.0;
  std::vector<SafetyEventRecord> events_;
  LoopStats loop_;
  TimingCollector timing_;
};

}  // namespace canefollow
