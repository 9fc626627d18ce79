#pragma once
// A streaming Butterworth low-pass for P_hc (spec/system.md section 3, item 7).
#include <array>
#include <vector>

namespace canefollow {

/// One biquad (or first-order section with b2 = a2 = 0), a0 = 1.
struct Biquad {
  double b0 = 1.0, b1 = 0.0, b2 = 0.0;
  double a1 = 0.0, a2 = 0.0;
};

/// A digital Butterworth low-pass as second-order sections, designed from the analog
/// prototype by the bilinear transform with the cutoff prewarped (scipy.signal.butter).
class ButterworthDesign {
 public:
  static constexpr int kMaxOrder = 8;
  static constexpr int kMaxSections = kMaxOrder / 2;

  /// Needs 1 <= order <= kMaxOrder and 0 < cutoff_hz < sample_rate_hz / 2 (filter.order,
  /// filter.cutoff_hz and rate_hz as validate() allows them; asserted in debug builds).
  ButterworthDesign(int order, double cutoff_hz, double sample_rate_hz);

  int order() const { return order_; }
  int n_sections() const { return n_sections_; }
  const Biquad& section(int i) const { return sections_[static_cast<std::size_t>(i)]; }

  /// The direct-form transfer function b(z) / a(z) (coefficients of z^0, z^-1, ...), as
  /// scipy.signal.butter(order, cutoff_hz, fs=sample_rate_hz) returns it. Configuration time.
  void transfer_function(std::vector<double>& b, std::vector<double>& a) const;

 private:
  int order_ = 0;
  int n_sections_ = 0;
  std::array<Biquad, kMaxSections> sections_{};
};

/// Streams one channel through a design (transposed direct form II per section). No
/// allocation per sample. The first sample initialises the state to steady state, so a
/// constant input passes with no start-up transient.
class ButterworthFilter {
 public:
  explicit ButterworthFilter(const ButterworthDesign& design) : design_(design) {}
  double filter(double x);
  void reset() { initialised_ = false; }
  bool initialised() const { return initialised_; }

 private:
  ButterworthDesign design_;
  std::array<std::array<double, 2>, ButterworthDesign::kMaxSections> state_{};
  bool initialised_ = false;
};

}  // namespace canefollow
