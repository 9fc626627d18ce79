#pragma once
// The distribution of a per-tick duration (a stage's compute time, a frame's age when its
// command was written) for summaries: the median, the 99th percentile and the maximum, by
// nearest rank over every sample of the run (docs/timing.md).
#include <cstddef>
#include <vector>

namespace canefollow {

/// The q-quantile by nearest rank: the ceil(q n)-th smallest of n values (the smallest for
/// q = 0), NaN for none. `q` in [0, 1]. Reorders `values`.
double quantile_nearest_rank(std::vector<double>& values, double q);

struct LatencyQuantiles {
  std::size_t samples = 0;
  double p50_s = 0.0;  // NaN without samples
  double p99_s = 0.0;
  double max_s = 0.0;
};

/// Collects one duration per tick (s). NaN samples (a tick without the quantity, e.g. no
/// frame) are counted apart and left out of the quantiles.
class LatencyAccumulator {
 public:
  /// `expected_samples`: reserved up front (a 10 min run at 120 Hz is 72,000 ticks).
  explicit LatencyAccumulator(std::size_t expected_samples = 0);
  void add(double duration_s);
  LatencyQuantiles quantiles() const;
  std::size_t missing() const { return missing_; }

 private:
  std::vector<double> samples_;
  std::size_t missing_ = 0;
};

}  // namespace canefollow
