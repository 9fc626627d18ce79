#pragma once
// The image geometry of a tag's quad that the geometric cameras' detections
// (geometric_cameras.cpp) and their outliers (camera_outliers.cpp) share.
#include <array>
#include <cmath>

#include "canefollow/geometry/geometry.hpp"

namespace canefollow::sim::camera_detail {

// Intersection of the diagonals of a quad (the tag centre the library reports comes from
// the homography, which maps the tag centre to this point).
inline Vec2 diagonal_intersection(const std::array<Vec2, 4>& c) {
  const Vec2 d1 = c[2] - c[0];
  const Vec2 d2 = c[3] - c[1];
  const double den = d1.x() * d2.y() - d1.y() * d2.x();
  if (std::abs(den) < 1e-12) return 0.25 * (c[0] + c[1] + c[2] + c[3]);
  const Vec2 r = c[1] - c[0];
  const double u = (r.x() * d2.y() - r.y() * d2.x()) / den;
  return c[0] + u * d1;
}

}  // namespace canefollow::sim::camera_detail
