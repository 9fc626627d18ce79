#pragma once
// The watchdog's braking ramp (spec/protocol.md, "Watchdog") as one pure step. The firmware
// core runs it on its wheel setpoints; the simulator's serial trial runs it on the simulated
// wheels while the link is down, so both brake the same way. Portable: no heap, no exceptions.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace canefollow::firmware {

/// One step of the ramp to rest: scales every wheel speed by one common factor so that the
/// largest |speed| falls by `max_step` (same unit as the speeds), or sets all to zero once it
/// is at most `max_step`. The ratios between the wheels stay as they were, so the body keeps
/// its direction of motion and its turn ratio while it slows (no veer), and every wheel reaches
/// zero on the same step. A non-finite speed or step stops all wheels at once; a negative step
/// counts as zero (never speeds up).
template <typename T, std::size_t N>
void ramp_toward_rest(std::array<T, N>& speeds, T max_step) {
  max_step = std::max(max_step, T{0});  // a NaN stays NaN and stops below
  T largest = T{0};
  bool finite = true;
  for (const T s : speeds) {
    if (!std::isfinite(s)) finite = false;
    largest = std::max(largest, std::abs(s));
  }
  if (!finite || !(largest - max_step > T{0})) {
    speeds.fill(T{0});
    return;
  }
  const T factor = (largest - max_step) / largest;  // in [0, 1]
  for (T& s : speeds) s *= factor;
}

}  // namespace canefollow::firmware
