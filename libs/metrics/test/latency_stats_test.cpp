#include "canefollow/metrics/latency_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace canefollow {
namespace {

// Nearest rank, counted by hand: of 1..10, the ceil(0.5 * 10) = 5th smallest is 5, the
// ceil(0.99 * 10) = 10th is 10, q = 0 gives the smallest, q = 0.31 the ceil(3.1) = 4th.
TEST(QuantileNearestRank, CountsRanksByHand) {
  std::vector<double> v{7, 3, 10, 1, 9, 2, 8, 4, 6, 5};
  EXPECT_DOUBLE_EQ(quantile_nearest_rank(v, 0.5), 5.0);
  EXPECT_DOUBLE_EQ(quantile_nearest_rank(v, 0.99), 10.0);
  EXPECT_DOUBLE_EQ(quantile_nearest_rank(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile_nearest_rank(v, 0.31), 4.0);
  std::vector<double> none;
  EXPECT_TRUE(std::isnan(quantile_nearest_rank(none, 0.5)));
}

// 200 ticks at 1 ms and two slow ones (20 ms, 30 ms): the median stays 1 ms; the p99 is the
// ceil(0.99 * 202) = 200th smallest, still 1 ms; the maximum shows the slow tick. NaN samples
// (ticks without a frame) are counted apart and change none of them.
TEST(LatencyAccumulator, MedianP99AndMaxOverTheSamples) {
  LatencyAccumulator acc(16);
  for (int i = 0; i < 200; ++i) acc.add(1e-3);
  acc.add(20e-3);
  acc.add(30e-3);
  acc.add(std::nan(""));
  const LatencyQuantiles q = acc.quantiles();
  EXPECT_EQ(q.samples, 202u);
  EXPECT_EQ(acc.missing(), 1u);
  EXPECT_DOUBLE_EQ(q.p50_s, 1e-3);
  EXPECT_DOUBLE_EQ(q.p99_s, 1e-3);
  EXPECT_DOUBLE_EQ(q.max_s, 30e-3);
  // Three slow ticks of 100: the p99 (99th smallest) is the second slowest.
  LatencyAccumulator tail;
  for (int i = 0; i < 97; ++i) tail.add(1e-3);
  tail.add(5e-3);
  tail.add(6e-3);
  tail.add(7e-3);
  EXPECT_DOUBLE_EQ(tail.quantiles().p99_s, 6e-3);
}

TEST(LatencyAccumulator, NoSamplesIsNan) {
  const LatencyQuantiles q = LatencyAccumulator().quantiles();
  EXPECT_EQ(q.samples, 0u);
  EXPECT_TRUE(std::isnan(q.p50_s));
  EXPECT_TRUE(std::isnan(q.max_s));
}

}  // namespace
}  // namespace canefollow
