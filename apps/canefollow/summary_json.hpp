#pragma once
// summary.json of a trial (spec/interfaces.md, docs/metrics.md), built with nlohmann-json.
// Measured numbers carry 6 significant digits and times 4 decimals (what the file has always
// held); a number that is not finite is null.
#include <string>

namespace canefollow {

struct TrialResult;
namespace sim {
struct WorldRealism;
struct WorldDeviation;
}  // namespace sim

/// summary.json's `world` (TrialResult::world_json): `--world`, the realism switches of the
/// scenario and the drawn calibration errors.
std::string world_summary_json(const std::string& world, const sim::WorldRealism& realism,
                               const sim::WorldDeviation& deviation);

}  // namespace canefollow
