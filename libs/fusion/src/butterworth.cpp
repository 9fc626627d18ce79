#include "canefollow/fusion/butterworth.hpp"

#include <cmath>
#include <complex>

#include "canefollow/geometry/expects.hpp"
#include "canefollow/geometry/geometry.hpp"

namespace canefollow {

ButterworthDesign::ButterworthDesign(int order, double cutoff_hz, double sample_rate_hz) {
  // The parameter table's ranges of rate_hz, filter.order and filter.cutoff_hz (validate()).
  CF_EXPECTS(sample_rate_hz > 0.0 && std::isfinite(sample_rate_hz), "rate_hz finite and > 0");
  CF_EXPECTS(order >= 1 && order <= kMaxOrder, "filter.order in [1, kMaxOrder]");
  CF_EXPECTS(cutoff_hz > 0.0 && cutoff_hz < 0.5 * sample_rate_hz,
             "filter.cutoff_hz in (0, rate_hz / 2)");
  order_ = order;
  n_sections_ = (order + 1) / 2;
  const double fs2 = 2.0 * sample_rate_hz;
  // Prewarp: the analog cutoff that the bilinear transform maps onto cutoff_hz.
  const double warped_radps = fs2 * std::tan(kPi * cutoff_hz / sample_rate_hz);
  // Analog prototype poles exp(j pi (2k + N + 1) / (2N)), k = 0..N-1, in the left half plane;
  // take the upper-half-plane ones (and the real pole for odd N), one section each.
  for (int k = 0; k < n_sections_; ++k) {
    const double angle = kPi * (2.0 * k + order + 1.0) / (2.0 * order);
    const std::complex<double> p_analog = warped_radps * std::polar(1.0, angle);
    // Bilinear transform s = 2 fs (z - 1) / (z + 1): z = (2 fs + s) / (2 fs - s).
    const std::complex<double> p_z = (fs2 + p_analog) / (fs2 - p_analog);
    Biquad& q = sections_[static_cast<std::size_t>(k)];
    const bool real_pole = (2 * k + 1 == order);
    if (real_pole) {
      // First-order section, zero at z = -1, unity gain at DC: H(1) = g * 2 / (1 - p) = 1.
      const double p = p_z.real();
      const double g = 0.5 * (1.0 - p);
      q = Biquad{g, g, 0.0, -p, 0.0};
    } else {
      // Conjugate pair, double zero at z = -1, unity gain at DC: g * 4 / a(1) = 1.
      const double a1 = -2.0 * p_z.real();
      const double a2 = std::norm(p_z);
      const double g = 0.25 * (1.0 + a1 + a2);
      q = Biquad{g, 2.0 * g, g, a1, a2};
    }
  }
}

void ButterworthDesign::transfer_function(std::vector<double>& b, std::vector<double>& a) const {
  b.assign(1, 1.0);
  a.assign(1, 1.0);
  auto multiply = [](std::vector<double>& poly, const std::array<double, 3>& f, int n) {
    std::vector<double> out(poly.size() + static_cast<std::size_t>(n) - 1, 0.0);
    for (std::size_t i = 0; i < poly.size(); ++i) {
      for (int j = 0; j < n; ++j)
        out[i + static_cast<std::size_t>(j)] += poly[i] * f[static_cast<std::size_t>(j)];
    }
    poly = out;
  };
  for (int i = 0; i < n_sections_; ++i) {
    const Biquad& q = sections_[static_cast<std::size_t>(i)];
    const int n = (q.b2 == 0.0 && q.a2 == 0.0) ? 2 : 3;
    multiply(b, {q.b0, q.b1, q.b2}, n);
    multiply(a, {1.0, q.a1, q.a2}, n);
  }
}

double ButterworthFilter::filter(double x) {
  const int n = design_.n_sections();
  if (!initialised_) {
    // Steady state of every section for a constant input x (unity DC gain, so each section
    // passes x on): s1 = (b1 - a1) x + s2, s2 = (b2 - a2) x.
    for (int i = 0; i < n; ++i) {
      const Biquad& q = design_.section(i);
      auto& s = state_[static_cast<std::size_t>(i)];
      s[1] = (q.b2 - q.a2) * x;
      s[0] = (q.b1 - q.a1) * x + s[1];
    }
    initialised_ = true;
  }
  double v = x;
  for (int i = 0; i < n; ++i) {
    const Biquad& q = design_.section(i);
    auto& s = state_[static_cast<std::size_t>(i)];
    const double y = q.b0 * v + s[0];
    s[0] = q.b1 * v - q.a1 * y + s[1];
    s[1] = q.b2 * v - q.a2 * y;
    v = y;
  }
  return v;
}

}  // namespace canefollow
