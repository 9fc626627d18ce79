#include "canefollow/fusion/tag_to_leg.hpp"

#include <cmath>

namespace canefollow {

Pose3 X_tag_leg(TagSlot slot, bool mirrored, double calf_radius_m, double l_t_m, double d_t_m) {
  // The printed 0.866 and 0.5 are cos 30 deg and sin 30 deg (the tags sit at 120 deg).
  const double c = std::sqrt(3.0) / 2.0;
  const double h = 0.5;
  const double s = calf_radius_m + l_t_m;
  // sign = +1 for t0 / t2 (eq. 3), -1 for t1 / t3 (eq. 4).
  const double sign = slot == TagSlot::kFirst ? 1.0 : -1.0;
  Mat3 R_tag_leg;
  R_tag_leg << c, -sign * h, 0.0,  //
      0.0, 0.0, -1.0,              //
      sign * h, c, 0.0;
  Vec3 p_tag_leg(sign * (h * s - d_t_m), 0.0, c * s);
  if (mirrored) {
    // side: left: D X S, D = diag(-1, 1, 1) on the tag side, S = diag(1, -1, 1) on the leg
    // side (spec/system.md section 3). The rotation stays proper: det(D) det(S) = +1.
    const Mat3 D = Vec3(-1.0, 1.0, 1.0).asDiagonal();
    const Mat3 S = Vec3(1.0, -1.0, 1.0).asDiagonal();
    R_tag_leg = D * R_tag_leg * S;
    p_tag_leg = D * p_tag_leg;
  }
  Pose3 X = Pose3::Identity();
  X.linear() = R_tag_leg;
  X.translation() = p_tag_leg;
  return X;
}

}  // namespace canefollow
