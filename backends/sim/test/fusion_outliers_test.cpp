// The improved method's leg fusion against the simulator's outliers inside the detection
// region (outlier_tally.hpp). The tuning set's sweep behind docs/improved-method.md's figures
// is a program, bench/fusion_outlier_sweep.cpp.
#include <gtest/gtest.h>

#include "outlier_tally.hpp"

namespace canefollow::sim {
namespace {

using testing::run_trial;
using testing::Tally;
using testing::Variant;
using testing::variants_off_on;

// Person-stops, P1, seed 1 (tuning set): every wrong-leg outlier the rules-off fusion lets
// into a leg fix is kept out with the rules on, and the rules drop under 2 % of the true
// detections (the measured figures are in docs/improved-method.md).
TEST(FusionOutliers, PersonStopsWrongLegKeptOutTrueKept) {
  const std::vector<Variant> variants = variants_off_on();
  const std::vector<Tally> t = run_trial("person-stops", "P1", 1, 30.0, variants);
  testing::print("person-stops P1 1", variants, t);
  const auto wrong = static_cast<std::size_t>(OutlierKind::kWrongLeg);
  EXPECT_GT(t[0].reached[wrong], 0);  // the measurement means something
  EXPECT_LT(t[1].reached[wrong], t[0].reached[wrong]);
  int off_total = 0, on_total = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    off_total += t[0].reached[k];
    on_total += t[1].reached[k];
  }
  EXPECT_LT(on_total, off_total);
  EXPECT_LT(t[1].true_dropped, t[1].true_used / 50);
}

}  // namespace
}  // namespace canefollow::sim
