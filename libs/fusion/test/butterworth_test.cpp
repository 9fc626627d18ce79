// The Butterworth low-pass on P_hc. Reference coefficients are scipy's, pasted from
// /usr/bin/python3 (scipy.signal.butter) with the exact call in each comment.
#include "canefollow/fusion/butterworth.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <stdexcept>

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

TEST(Butterworth, RefusesTheCutoffAtOrAboveNyquistNamingTheField) {
  // The paper's 100 Hz at 120 Hz (spec/system.md section 3, item 7).
  EXPECT_THAT([] { ButterworthDesign(2, 100.0, 120.0); },
              testing::ThrowsMessage<std::invalid_argument>(testing::AllOf(
                  testing::HasSubstr("filter.cutoff_hz = 100"), testing::HasSubstr("< 60"))));
  EXPECT_THROW(ButterworthDesign(2, 60.0, 120.0), std::invalid_argument);
  EXPECT_THROW(ButterworthDesign(2, 0.0, 120.0), std::invalid_argument);
  EXPECT_THROW(ButterworthDesign(2, -1.0, 120.0), std::invalid_argument);
  EXPECT_NO_THROW(ButterworthDesign(2, 59.9, 120.0));
}

TEST(Butterworth, RefusesAnOrderOutsideOneToEight) {
  EXPECT_THAT([] { ButterworthDesign(0, 6.0, 120.0); },
              testing::ThrowsMessage<std::invalid_argument>(
                  testing::HasSubstr("filter.order = 0 is out of range: allowed 1 to 8")));
  EXPECT_THROW(ButterworthDesign(9, 6.0, 120.0), std::invalid_argument);
}

}  // namespace
}  // namespace canefollow
