// The Butterworth low-pass on P_hc. Reference coefficients are scipy's, pasted from
// /usr/bin/python3 (scipy.signal.butter) with the exact call in each comment.
#include "canefollow/fusion/butterworth.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>

#include "canefollow/config/config.hpp"
#include "canefollow/config/validated_config.hpp"
#include "canefollow/geometry/geometry.hpp"

namespace canefollow {
namespace {

void expect_coefficients(const ButterworthDesign& d, const std::vector<double>& b_ref,
                         const std::vector<double>& a_ref) {
  std::vector<double> b, a;
  d.transfer_function(b, a);
  ASSERT_EQ(b.size(), b_ref.size());
  ASSERT_EQ(a.size(), a_ref.size());
  for (std::size_t i = 0; i < b.size(); ++i) EXPECT_NEAR(b[i], b_ref[i], 1e-12) << "b" << i;
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], a_ref[i], 1e-12) << "a" << i;
}

TEST(Butterworth, SecondOrderSixHertzAt120MatchesScipy) {
  // butter(2, 6, fs=120)
  expect_coefficients(ButterworthDesign(2, 6.0, 120.0),
                      {0.02008336556421124, 0.04016673112842247, 0.02008336556421124},
                      {1.0, -1.5610180758007182, 0.6413515380575631});
}

TEST(Butterworth, FourthOrderTenHertzAt120MatchesScipy) {
  // butter(4, 10, fs=120)
  expect_coefficients(
      ButterworthDesign(4, 10.0, 120.0),
      {0.00257643442532262, 0.01030573770129048, 0.01545860655193572, 0.01030573770129048,
       0.00257643442532262},
      {1.0, -2.6386277438912478, 2.769309786151488, -1.339280761265205, 0.2498216698101263});
}

TEST(Butterworth, ThirdOrderTwentyHertzAt120MatchesScipy) {
  // butter(3, 20, fs=120): the odd order exercises the first-order section.
  expect_coefficients(
      ButterworthDesign(3, 20.0, 120.0),
      {0.06385592453247636, 0.1915677735974291, 0.1915677735974291, 0.06385592453247636},
      {1.0, -0.965779713179161, 0.5826441659843022, -0.10601705654533039});
}

// Frequency response as the product of the sections (better conditioned than the expanded
// polynomial at order 8).
std::complex<double> response(const ButterworthDesign& d, double f_hz, double fs_hz) {
  const std::complex<double> z1 = std::polar(1.0, -2.0 * kPi * f_hz / fs_hz);
  std::complex<double> h = 1.0;
  for (int i = 0; i < d.n_sections(); ++i) {
    const Biquad& q = d.section(i);
    h *= (q.b0 + q.b1 * z1 + q.b2 * z1 * z1) / (1.0 + q.a1 * z1 + q.a2 * z1 * z1);
  }
  return h;
}

TEST(Butterworth, UnityGainAtDcAndMinus3dBAtTheCutoff) {
  // A Butterworth magnitude is 1 at DC and 1/sqrt(2) (-3.01 dB) at the (prewarped) cutoff.
  for (int order : {1, 2, 3, 4, 8}) {
    ButterworthDesign d(order, 6.0, 120.0);
    EXPECT_NEAR(std::abs(response(d, 0.0, 120.0)), 1.0, 1e-12) << order;
    EXPECT_NEAR(std::abs(response(d, 6.0, 120.0)), 1.0 / std::sqrt(2.0), 1e-9) << order;
  }
}

TEST(Butterworth, ConstantInputPassesWithNoStartupTransient) {
  ButterworthFilter f(ButterworthDesign(4, 6.0, 120.0));
  for (int i = 0; i < 50; ++i) EXPECT_NEAR(f.filter(0.73), 0.73, 1e-12) << i;
}

TEST(Butterworth, StreamingMatchesTheDirectFormDifferenceEquation) {
  // y[n] = sum b_i x[n-i] - sum_{i>0} a_i y[n-i] from zero state, against the section
  // filter started at zero (first sample 0).
  ButterworthDesign d(4, 10.0, 120.0);
  std::vector<double> b, a;
  d.transfer_function(b, a);
  ButterworthFilter f(d);
  std::vector<double> x(200), y(200, 0.0);
  for (std::size_t n = 0; n < x.size(); ++n)
    x[n] = n == 0 ? 0.0 : std::sin(0.3 * static_cast<double>(n)) + 0.5;
  for (std::size_t n = 0; n < x.size(); ++n) {
    double acc = 0.0;
    for (std::size_t i = 0; i < b.size() && i <= n; ++i) acc += b[i] * x[n - i];
    for (std::size_t i = 1; i < a.size() && i <= n; ++i) acc -= a[i] * y[n - i];
    y[n] = acc;
    EXPECT_NEAR(f.filter(x[n]), y[n], 1e-12) << n;
  }
}

/// What validate() (libs/config, the parameter table) says of the default configuration
/// with the filter's order and cutoff changed: its ConfigError's text, or "accepted".
std::string table_verdict(int order, double cutoff_hz) {
  Config cfg = default_config();  // rate_hz 120
  cfg.filter.order = order;
  cfg.filter.cutoff_hz = cutoff_hz;
  try {
    (void)validate(cfg);
    return "accepted";
  } catch (const ConfigError& e) {
    return e.what();
  }
}

// The design's ranges are the parameter table's (the constructor only asserts them): a
// cutoff at or above Nyquist or not above 0 is refused there, naming the key, the value and
// the bound; just below Nyquist both accept it.
TEST(Butterworth, TheTableRefusesTheCutoffAtOrAboveNyquistNamingTheField) {
  // The paper's 100 Hz at 120 Hz (spec/system.md section 3, item 7).
  EXPECT_EQ(table_verdict(2, 100.0),
            "config: filter.cutoff_hz = 100 must be below rate_hz / 2 = 60 Hz");
  EXPECT_EQ(table_verdict(2, 60.0),
            "config: filter.cutoff_hz = 60 must be below rate_hz / 2 = 60 Hz");
  EXPECT_EQ(table_verdict(2, 0.0), "config: filter.cutoff_hz = 0 must be >= 0.1 Hz");
  EXPECT_EQ(table_verdict(2, -1.0), "config: filter.cutoff_hz = -1 must be >= 0.1 Hz");
  EXPECT_EQ(table_verdict(2, 59.9), "accepted");
  EXPECT_NO_THROW(ButterworthDesign(2, 59.9, 120.0));
}

TEST(Butterworth, TheTableRefusesAnOrderOutsideOneToEight) {
  EXPECT_EQ(table_verdict(0, 6.0), "config: filter.order = 0 must be in [1, 8]");
  EXPECT_EQ(table_verdict(9, 6.0), "config: filter.order = 9 must be in [1, 8]");
  EXPECT_EQ(table_verdict(ButterworthDesign::kMaxOrder, 6.0), "accepted");
  EXPECT_NO_THROW(ButterworthDesign(ButterworthDesign::kMaxOrder, 6.0, 120.0));
}

}  // namespace
}  // namespace canefollow
