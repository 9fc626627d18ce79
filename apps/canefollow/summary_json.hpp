#pragma once
// summary.json of a trial (spec/interfaces.md, docs/metrics.md), built with nlohmann-json.
// Measured numbers carry 6 significant digits and times 4 decimals (what the file has always
// held); a number that is not finite is null.
#include <nlohmann/json.hpp>
#include <string>

namespace canefollow {

struct TrialResult;
struct LoopStats;
struct TimingSummary;

using SummaryJson = nlohmann::ordered_json;  // keys in the order written

/// A measured number at 6 significant digits; null when not finite.
SummaryJson summary_number(double v);
/// summary.json's `loop`: the loop's counts and the frames' ages (docs/timing.md).
SummaryJson loop_json(const LoopStats& loop, const TimingSummary& timing);
/// summary.json's `timing.stages_ms`: each stage's wall time, p50, p99 and max in ms.
SummaryJson stages_json(const TimingSummary& timing);
namespace sim {
struct WorldRealism;
struct WorldDeviation;
}  // namespace sim

/// summary.json's `world` (TrialResult::world_json): `--world`, the realism switches of the
/// scenario and the drawn calibration errors.
std::string world_summary_json(const std::string& world, const sim::WorldRealism& realism,
                               const sim::WorldDeviation& deviation);

}  // namespace canefollow
