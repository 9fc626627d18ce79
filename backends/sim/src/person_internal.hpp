#pragma once
// What the person's gait timing (person.cpp) and its body pose (person_pose.cpp) share.
#include <cmath>

namespace canefollow::sim::person_detail {

constexpr int kLeft = 0;
constexpr int kRight = 1;

// Phase of the fore-aft speed maximum after heel strike (fraction of the stride): the
// centre of mass is fastest in double support (Cavagna et al. 1977).
constexpr double kFastestPhase = 0.05;

inline double frac(double x) {
  return x - std::floor(x);
}

}  // namespace canefollow::sim::person_detail
