#pragma once
// What the family definitions (scenario_family.cpp) share with the transient sets
// (transient_sets.cpp).
#include <string>
#include <vector>

namespace canefollow::sim::family_detail {

// The values of a family's `dir` parameter: a lurch's four directions, a turn's two.
inline const std::vector<std::string> kDirs4 = {"forward", "backward", "toward", "away"};
inline const std::vector<std::string> kDirs2 = {"toward", "away"};

// The families' names, ", " between (for error messages).
std::string family_list();

}  // namespace canefollow::sim::family_detail
