#include "timing_summary.hpp"

#include "canefollow/runtime/following_loop.hpp"
#include "trial_output.hpp"

namespace canefollow {

TimingCollector::TimingCollector(std::size_t expected_ticks)
    : stages_{LatencyAccumulator(expected_ticks), LatencyAccumulator(expected_ticks),
              LatencyAccumulator(expected_ticks), LatencyAccumulator(expected_ticks),
              LatencyAccumulator(expected_ticks), LatencyAccumulator(expected_ticks),
              LatencyAccumulator(expected_ticks)},
      capture_to_command_(expected_ticks),
      arrival_to_command_(expected_ticks) {}

void TimingCollector::add(const TickRecord& rec, TrialWriter* writer) {
  const TickTiming& t = rec.timing;
  const TimingRow row = timing_row(rec);
  for (std::size_t i = 0; i < row.stages_s.size(); ++i) stages_[i].add(row.stages_s[i]);
  capture_to_command_.add(t.capture_to_command_s);
  arrival_to_command_.add(t.arrival_to_command_s);
  if (writer != nullptr) writer->write_timing(row);
}

TimingSummary TimingCollector::summary() const {
  TimingSummary s;
  for (std::size_t i = 0; i < stages_.size(); ++i) s.stages[i] = stages_[i].quantiles();
  s.capture_to_command = capture_to_command_.quantiles();
  s.arrival_to_command = arrival_to_command_.quantiles();
  return s;
}

}  // namespace canefollow
