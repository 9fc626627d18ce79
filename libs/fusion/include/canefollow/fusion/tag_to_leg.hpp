#pragma once
// Eqs. 3-4: the fixed transforms from each tag of a calf attachment to the leg frame.
#include "canefollow/geometry/geometry.hpp"

namespace canefollow {

/// Which tag of an attachment: slot 0 is t0 / t2 (eq. 3), slot 1 is t1 / t3 (eq. 4).
enum class TagSlot { kFirst = 0, kSecond = 1 };

/// X_tag_leg for the given slot with s = calf_radius_m + l_t_m. `mirrored` is the form for
/// `side: left` (D X S with D = diag(-1, 1, 1), S = diag(1, -1, 1), spec/system.md section 3).
Pose3 X_tag_leg(TagSlot slot, bool mirrored, double calf_radius_m, double l_t_m, double d_t_m);

}  // namespace canefollow
