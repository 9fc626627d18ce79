// summary.json (spec/interfaces.md): sim_trial.hpp's summary_json and the `world` part.
#include "summary_json.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "canefollow/runtime/following_loop.hpp"
#include "canefollow/sim/scenario.hpp"
#include "canefollow/sim/world_deviation.hpp"
#include "sim_trial.hpp"

namespace canefollow {

namespace {

using Json = nlohmann::ordered_json;  // keys in the order written

/// A measured number at 6 significant digits; null when not finite.
Json num(double v) {
  if (!std::isfinite(v)) return nullptr;
  return std::stod(fmt::format("{:.6g}", v));
}

/// A time at 4 decimals (0.1 ms); null when not finite.
Json time4(double t_s) {
  if (!std::isfinite(t_s)) return nullptr;
  return std::stod(fmt::format("{:.4f}", t_s));
}

Json stats_json(const ErrorStats& s) {
  return Json{{"samples", s.samples},
              {"x_mean_abs_m", num(s.x_mean_abs_m)},
              {"y_mean_abs_m", num(s.y_mean_abs_m)},
              {"theta_mean_abs_deg", num(s.theta_mean_abs_deg)},
              {"xy_mean_m", num(s.xy_mean_m)},
              {"x_rms_m", num(s.x_rms_m)},
              {"y_rms_m", num(s.y_rms_m)},
              {"theta_rms_deg", num(s.theta_rms_deg)},
              {"x_mean_m", num(s.x_mean_m)},
              {"y_mean_m", num(s.y_mean_m)},
              {"theta_mean_deg", num(s.theta_mean_deg)},
              {"xy_p95_m", num(s.xy_p95_m)},
              {"xy_max_m", num(s.xy_max_m)},
              {"theta_p95_deg", num(s.theta_p95_deg)},
              {"theta_max_deg", num(s.theta_max_deg)},
              {"xy_mean_offset_removed_m", num(s.xy_mean_offset_removed_m)}};
}

/// The three following errors (docs/metrics.md) into `out`, in this order.
void add_triple(Json& out, const ErrorTriple& e) {
  out["tracking"] = stats_json(e.tracking);
  out["tracking_pointfoot"] = stats_json(e.tracking_pointfoot);
  out["tracking_self"] = stats_json(e.tracking_self);
}

Json health_json(const TrialResult& r) {
  Json events = Json::array();
  for (const HealthEventRecord& e : r.health_events)
    events.push_back({{"t_s", time4(e.t_s)},
                      {"camera", e.camera},
                      {"kind", e.kind},
                      {"recovered", e.recovered},
                      {"duration_s", num(e.duration_s)},
                      {"message", e.message}});
  Json cameras = Json::array();
  for (std::size_t i = 0; i < r.cameras.size(); ++i) {
    const CameraHealthRecord& c = r.cameras[i];
    cameras.push_back({{"camera", i},
                       {"name", c.name},
                       {"frames", c.frames},
                       {"detections", c.detections},
                       {"ticks_leg_in_view", c.ticks_leg_in_view},
                       {"healthy", c.healthy}});
  }
  return Json{{"events", events}, {"cameras", cameras}};
}

/// Stops and stumbles (docs/metrics.md) of a following trial.
Json transients_json(const TrialResult& r) {
  const TransientSummary& ts = r.transient_summary;
  Json events = Json::array();
  for (const TransientRecord& e : r.transients)
    events.push_back({{"kind", e.kind},
                      {"t_s", time4(e.t_s)},
                      {"overshoot_m", num(e.overshoot_m)},
                      {"t_overshoot_s", time4(e.t_overshoot_s)},
                      {"recovery_s", num(e.recovery_s)}});
  return Json{{"stops", ts.stops},
              {"stumbles", ts.stumbles},
              {"max_overshoot_m", num(ts.max_overshoot_m)},
              {"max_recovery_s", num(ts.max_recovery_s)},
              {"not_recovered", ts.not_recovered},
              {"events", events}};
}

/// The drawn world against the belief (world_deviation.hpp), in the units its names carry.
Json deviation_json(const sim::WorldDeviation& d) {
  Json cams = Json::array();
  for (std::size_t i = 0; i < d.cameras.size(); ++i) {
    const sim::CameraDeviation& c = d.cameras[i];
    Json dist = Json::array();
    for (double k : c.distortion) dist.push_back(num(k));
    cams.push_back(Json{
        {"camera", i},
        {"fx_rel", num(c.fx_rel)},
        {"fy_rel", num(c.fy_rel)},
        {"cx_px", num(c.cx_px)},
        {"cy_px", num(c.cy_px)},
        {"distortion", dist},
        {"mount_xyz_mm", {num(1e3 * c.xyz_m.x()), num(1e3 * c.xyz_m.y()), num(1e3 * c.xyz_m.z())}},
        {"mount_rpy_deg", {num(c.rpy_deg.x()), num(c.rpy_deg.y()), num(c.rpy_deg.z())}}});
  }
  Json att = Json::array();
  for (std::size_t i = 0; i < d.attachments.size(); ++i) {
    const sim::AttachmentDeviation& a = d.attachments[i];
    att.push_back(Json{{"leg", i == 0 ? "left" : "right"},
                       {"along_calf_mm", num(1e3 * a.along_calf_m)},
                       {"about_calf_deg", num(a.about_calf_deg)},
                       {"tilt_x_deg", num(a.tilt_x_deg)},
                       {"tilt_y_deg", num(a.tilt_y_deg)}});
  }
  return Json{{"applied", d.applied},
              {"cameras", cams},
              {"tag_size_rel", num(d.tag_size_rel)},
              {"attachments", att},
              {"wheel_radius_rel", num(d.wheel_radius_rel)},
              {"a_plus_b_mm", num(1e3 * d.a_plus_b_m)},
              {"calf_radius_tape_mm", num(1e3 * d.calf_radius_tape_m)},
              {"ankle_below_tag_tape_mm", num(1e3 * d.ankle_below_tag_tape_m)}};
}

/// Users lost (docs/metrics.md) of a following trial.
Json user_lost_json(const TrialResult& r) {
  Json times = Json::array();
  for (double t : r.user_lost_t_s) times.push_back(time4(t));
  return Json{{"count", r.user_lost_t_s.size()},
              {"t_s", times},
              {"while_hidden_by_scenario", r.user_lost_sensing_events}};
}

}  // namespace

std::string world_summary_json(const std::string& world, const sim::WorldRealism& realism,
                               const sim::WorldDeviation& deviation) {
  const Json j{{"world", world},
               {"calibration_errors", realism.calibration_errors},
               {"gait_variability", realism.gait_variability},
               {"outliers", realism.outliers},
               {"image_effects", realism.image_effects},
               {"calibration", deviation_json(deviation)}};
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

namespace {

Json quantiles_ms(const LatencyQuantiles& q) {
  return {{"p50", num(1e3 * q.p50_s)}, {"p99", num(1e3 * q.p99_s)}, {"max", num(1e3 * q.max_s)}};
}

}  // namespace

SummaryJson summary_number(double v) {
  return num(v);
}

SummaryJson stages_json(const TimingSummary& t) {
  Json out;
  for (std::size_t i = 0; i < kTimingStages.size(); ++i)
    out[std::string(kTimingStages[i])] = quantiles_ms(t.stages[i]);
  return out;
}

SummaryJson loop_json(const LoopStats& loop, const TimingSummary& t) {
  return {{"ticks", loop.ticks},
          {"overruns", loop.overruns},
          {"max_late_ms", num(1e3 * loop.max_late_s)},
          {"stalls", loop.stalls},
          {"deadline_misses", loop.deadline_misses},
          {"capture_to_command_ms", quantiles_ms(t.capture_to_command)},
          {"arrival_to_command_ms", quantiles_ms(t.arrival_to_command)}};
}

std::string summary_json(const TrialResult& r) {
  Json j;
  j["scenario"] = r.scenario;
  j["subject"] = r.subject;
  j["ground"] = r.ground;
  j["method"] = r.method;
  j["sensing"] = r.sensing;
  j["seed"] = r.seed;
  j["duration_s"] = num(r.duration_s);
  j["distance_m"] = num(r.distance_m);
  j["mean_speed_mps"] = num(r.mean_speed_mps);
  add_triple(j, r.overall);
  Json segments = Json::array();
  for (const SegmentResult& s : r.segments) {
    Json seg{{"name", s.name}};
    add_triple(seg, s.errors);
    segments.push_back(seg);
  }
  j["segments"] = segments;
  j["estimation"] = stats_json(r.estimation);
  j["detection"] = {{"frames", r.frames},
                    {"left_leg_rate", num(r.left_leg_rate)},
                    {"right_leg_rate", num(r.right_leg_rate)},
                    {"tracking", r.detector_tracking},
                    {"full_searches", r.full_searches},
                    {"skipped_frames", r.skipped_frames}};
  Json events = Json::array();
  for (const SafetyEventRecord& e : r.events)
    events.push_back({{"t_s", time4(e.t_s)}, {"from", e.from}, {"to", e.to}, {"cause", e.cause}});
  j["safety"] = {{"max_speed_mps", num(r.max_speed_mps)},
                 {"max_accel_mps2", num(r.max_accel_mps2)},
                 {"max_wz_radps", num(r.max_wz_radps)},
                 {"max_true_speed_mps", num(r.max_true_speed_mps)},
                 {"events", events}};
  // Acquisition, camera health, transients and users lost apply to following trials only
  // (bench-velocity and the treadmill follow nobody: null).
  j["acquired"] = r.follows ? Json(r.acquired) : Json(nullptr);
  j["never_acquired"] = r.follows ? Json(!r.acquired) : Json(nullptr);
  j["time_to_acquire_s"] = r.follows && r.acquired ? num(r.time_to_acquire_s) : Json(nullptr);
  j["health"] = health_json(r);
  j["transients"] = r.follows ? transients_json(r) : Json(nullptr);
  j["user_lost"] = r.follows ? user_lost_json(r) : Json(nullptr);
  j["link"] = {{"commands_sent", r.commands_sent},
               {"host_rx_errors", r.host_rx_errors},
               {"host_lost_frames", r.host_lost_frames},
               {"mcu_rx_errors", r.mcu_rx_errors}};
  j["loop"] = loop_json(r.loop, r.timing);
  Json velocity = Json::array();
  for (const VelocitySegmentResult& v : r.velocity_tracking)
    velocity.push_back({{"axis", v.axis},
                        {"amplitude", num(v.amplitude)},
                        {"frequency_hz", num(v.frequency_hz)},
                        {"mean_abs_error", num(v.mean_abs_error)},
                        {"samples", v.samples}});
  j["velocity_tracking"] = velocity;
  j["timing"] = {{"wall_s", num(r.wall_s)},
                 {"realtime_factor", num(r.realtime_factor)},
                 {"stages_ms", stages_json(r.timing)}};
  j["interrupted"] = r.interrupted;
  j["world"] = r.world_json.empty() ? Json(nullptr) : Json::parse(r.world_json);
  // A name that is not UTF-8 (a camera's, a file's) is written with U+FFFD, not refused.
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

}  // namespace canefollow
