#include "canefollow/metrics/latency_stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace canefollow {

double quantile_nearest_rank(std::vector<double>& values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double n = static_cast<double>(values.size());
  const auto rank = static_cast<std::size_t>(std::ceil(std::clamp(q, 0.0, 1.0) * n));
  const auto nth = values.begin() + static_cast<std::ptrdiff_t>(std::max<std::size_t>(rank, 1) - 1);
  std::nth_element(values.begin(), nth, values.end());
  return *nth;
}

LatencyAccumulator::LatencyAccumulator(std::size_t expected_samples) {
  samples_.reserve(expected_samples);
}

void LatencyAccumulator::add(double duration_s) {
  if (std::isnan(duration_s)) {
    ++missing_;
    return;
  }
  samples_.push_back(duration_s);
}

LatencyQuantiles LatencyAccumulator::quantiles() const {
  LatencyQuantiles out;
  out.samples = samples_.size();
  std::vector<double> v = samples_;
  out.p50_s = quantile_nearest_rank(v, 0.50);
  out.p99_s = quantile_nearest_rank(v, 0.99);
  out.max_s =
      v.empty() ? std::numeric_limits<double>::quiet_NaN() : *std::max_element(v.begin(), v.end());
  return out;
}

}  // namespace canefollow
