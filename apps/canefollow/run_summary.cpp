#include "run_summary.hpp"

#include <cmath>

#include "canefollow/control/safety_supervisor.hpp"
#include "summary_json.hpp"
#include "trial_output.hpp"

namespace canefollow {

void RunSummaryCollector::add(const TickRecord& rec, TrialWriter& writer) {
  t_last_s_ = rec.t_s;
  left_seen_ += rec.fusion->leg(Leg::kLeft).n_used > 0 ? 1 : 0;
  right_seen_ += rec.fusion->leg(Leg::kRight).n_used > 0 ? 1 : 0;
  const TickCommand& cmd = *rec.command;
  if (cmd.has_event)
    events_.push_back(
        {cmd.event.t_s, to_string(cmd.event.from), to_string(cmd.event.to), cmd.event.cause});
  loop_ = rec.loop;
  timing_.add(rec, &writer);
}

void RunSummaryCollector::fill(RunSummary& s) const {
  s.duration_s = t_last_s_;
  s.left_seen = left_seen_;
  s.right_seen = right_seen_;
  s.events = events_;
  s.loop = loop_;
  s.timing = timing_.summary();
}

std::string run_summary_json(const RunSummary& s) {
  SummaryJson j;
  j["mode"] = "robot";
  j["method"] = s.method;
  j["duration_s"] = summary_number(s.duration_s);
  const double ticks = s.loop.ticks > 0 ? static_cast<double>(s.loop.ticks) : kNan;
  j["detection"] = {{"frames", s.loop.ticks},
                    {"left_leg_rate", summary_number(static_cast<double>(s.left_seen) / ticks)},
                    {"right_leg_rate", summary_number(static_cast<double>(s.right_seen) / ticks)},
                    {"tracking", s.detector_tracking},
                    {"full_searches", s.full_searches},
                    {"skipped_frames", s.skipped_frames}};
  SummaryJson events = SummaryJson::array();
  for (const SafetyEventRecord& e : s.events)
    events.push_back(
        {{"t_s", summary_number(e.t_s)}, {"from", e.from}, {"to", e.to}, {"cause", e.cause}});
  j["safety"] = {{"events", events}};
  j["loop"] = loop_json(s.loop, s.timing);
  j["timing"] = {
      {"wall_s", summary_number(s.wall_s)},
      {"realtime_factor", summary_number(s.wall_s > 0.0 ? s.duration_s / s.wall_s : kNan)},
      {"stages_ms", stages_json(s.timing)}};
  j["capture"] = s.capture_json.empty()
                     ? SummaryJson(nullptr)
                     : SummaryJson::parse(s.capture_json).value("cameras", SummaryJson());
  return j.dump(2, ' ', false, SummaryJson::error_handler_t::replace) + "\n";
}

}  // namespace canefollow
