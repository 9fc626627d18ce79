// The tuning and held-out sets of docs/transients.md: subjects, seeds and each family's
// parameter points.
#include <string>
#include <utility>
#include <vector>

#include "canefollow/sim/scenario_family.hpp"
#include "scenario_family_internal.hpp"

namespace canefollow::sim {

using family_detail::family_list;
using family_detail::kDirs2;
using family_detail::kDirs4;

const char* transient_set_name(TransientSet set) {
  return set == TransientSet::kTuning ? "tuning" : "heldout";
}

const std::vector<std::string>& transient_subjects(TransientSet set) {
  static const std::vector<std::string> tuning = {"P1", "P2", "P4", "I1"};
  static const std::vector<std::string> heldout = {"P3", "P5", "P6", "I2", "I3"};
  return set == TransientSet::kTuning ? tuning : heldout;
}

const std::vector<std::uint64_t>& transient_seeds(TransientSet set) {
  static const std::vector<std::uint64_t> tuning = {1, 2, 3};
  static const std::vector<std::uint64_t> heldout = {101, 102, 103};
  return set == TransientSet::kTuning ? tuning : heldout;
}

std::vector<std::string> transient_scenarios(TransientSet set, const std::string& family) {
  const bool t = set == TransientSet::kTuning;
  // docs/transients.md, "Family parameters": no held-out value equals a tuning value.
  std::vector<std::pair<std::string, std::vector<std::string>>> points;
  {
    std::vector<std::string> v;
    for (const char* r :
         t ? std::vector<const char*>{"1.5", "3"} : std::vector<const char*>{"1", "2", "4"})
      v.push_back(std::string("r=") + r);
    points.push_back({"s-bend", v});
  }
  {
    std::vector<std::string> v;
    const std::vector<std::string> ar =
        t ? std::vector<std::string>{"a=75:r=0.75", "a=120:r=0.75"}
          : std::vector<std::string>{"a=60:r=0.5", "a=100:r=1", "a=135:r=0.6"};
    for (const auto& d : kDirs2)
      for (const auto& p : ar) v.push_back("dir=" + d + ":" + p);
    points.push_back({"turn", v});
  }
  {
    std::vector<std::string> v;
    const std::vector<std::string> l = t ? std::vector<std::string>{"0.1", "0.2"}
                                         : std::vector<std::string>{"0.05", "0.15", "0.25"};
    for (const auto& d : kDirs4)
      for (const auto& x : l) v.push_back("dir=" + d + ":lurch=" + x);
    points.push_back({"stumble", v});
  }
  points.push_back({"stumble-stop", t ? std::vector<std::string>{"dir=forward:lurch=0.15:gap=0.5",
                                                                 "dir=away:lurch=0.15:gap=1",
                                                                 "dir=toward:lurch=0.1:gap=0.5"}
                                      : std::vector<std::string>{"dir=forward:lurch=0.2:gap=0.3",
                                                                 "dir=backward:lurch=0.1:gap=0.75",
                                                                 "dir=toward:lurch=0.25:gap=1.5",
                                                                 "dir=away:lurch=0.05:gap=0.3"}});
  points.push_back(
      {"turn-stop",
       t ? std::vector<std::string>{"dir=toward:a=90:gap=0.5", "dir=away:a=90:gap=1"}
         : std::vector<std::string>{"dir=toward:a=135:gap=0.3", "dir=away:a=60:gap=1.5",
                                    "dir=away:a=120:gap=0.3"}});
  points.push_back({"speed", t ? std::vector<std::string>{"v=0.6", "v=1.2"}
                               : std::vector<std::string>{"v=0.4", "v=0.9", "v=1.6"}});
  points.push_back(
      {"left-side", t ? std::vector<std::string>{"r=1.5:lurch=0.1"}
                      : std::vector<std::string>{"r=1:lurch=0.05", "r=2.5:lurch=0.2"}});
  points.push_back(
      {"cameras", t ? std::vector<std::string>{"layout=three:r=1.5", "layout=high:r=1.5"}
                    : std::vector<std::string>{"layout=three:r=2.5", "layout=high:r=1"}});
  std::vector<std::string> out;
  for (const auto& [fam, ps] : points) {
    if (!family.empty() && fam != family) continue;
    // The canonical spelling: every parameter, defaults filled in.
    for (const auto& p : ps) out.push_back(family_scenario(kFamilyPrefix + fam + ":" + p).name);
  }
  if (!family.empty() && out.empty())
    throw ScenarioError("transients: family '" + family +
                        "' is not a family; allowed: " + family_list());
  return out;
}

}  // namespace canefollow::sim
