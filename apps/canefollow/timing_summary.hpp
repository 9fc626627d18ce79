#pragma once
// The loop's timing over a trial or a run (docs/timing.md): per tick the stages' wall times
// and the frames' ages on the loop's clock, summarised as median, p99 and maximum for
// summary.json, and timing.csv's rows.
#include <array>
#include <cstddef>
#include <string_view>

#include "canefollow/metrics/latency_stats.hpp"

namespace canefollow {

struct TickRecord;
class TrialWriter;

/// The stages of runtime TickTiming, in timing.csv's order.
inline constexpr std::array<std::string_view, 7> kTimingStages{"read",    "detect", "pose", "fuse",
                                                               "control", "write",  "total"};

struct TimingSummary {
  std::array<LatencyQuantiles, 7> stages{};  // wall time, kTimingStages' order
  LatencyQuantiles capture_to_command{};     // loop clock: the oldest new frame of each tick
  LatencyQuantiles arrival_to_command{};
};

class TimingCollector {
 public:
  /// `expected_ticks` reserves the sample buffers (duration times rate).
  explicit TimingCollector(std::size_t expected_ticks = 0);
  /// Adds the tick; writes its timing.csv row when `writer` is given.
  void add(const TickRecord& rec, TrialWriter* writer);
  TimingSummary summary() const;

 private:
  std::array<LatencyAccumulator, 7> stages_;
  LatencyAccumulator capture_to_command_, arrival_to_command_;
};

}  // namespace canefollow
