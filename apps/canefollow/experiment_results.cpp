#include "experiment_results.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

namespace canefollow {

namespace {

using nlohmann::json;

const json& at(const json& j, const std::string& pointer) {
  const json::json_pointer p(pointer);
  if (!j.contains(p)) throw SummaryError(fmt::format("{}: missing", pointer));
  return j.at(p);
}

/// A number, or NaN where the summary has null (a non-finite value).
double number(const json& j, const std::string& pointer) {
  const json& v = at(j, pointer);
  if (v.is_null()) return std::nan("");
  if (!v.is_number())
    throw SummaryError(fmt::format("{}: '{}' is not a number", pointer, v.dump()));
  return v.get<double>();
}

std::uint64_t count(const json& j, const std::string& pointer) {
  const json& v = at(j, pointer);
  if (v.is_number_unsigned()) return v.get<std::uint64_t>();
  if (v.is_number_integer() && v.get<std::int64_t>() >= 0)
    return static_cast<std::uint64_t>(v.get<std::int64_t>());
  throw SummaryError(fmt::format("{}: '{}' is not a whole number >= 0", pointer, v.dump()));
}

std::string text(const json& j, const std::string& pointer) {
  const json& v = at(j, pointer);
  if (!v.is_string())
    throw SummaryError(fmt::format("{}: '{}' is not a string", pointer, v.dump()));
  return v.get<std::string>();
}

const json& array(const json& j, const std::string& pointer) {
  const json& v = at(j, pointer);
  if (!v.is_array()) throw SummaryError(fmt::format("{}: '{}' is not a list", pointer, v.dump()));
  return v;
}

ErrorStats stats(const json& j, const std::string& p) {
  ErrorStats s;
  s.samples = static_cast<std::size_t>(count(j, p + "/samples"));
  s.x_mean_abs_m = number(j, p + "/x_mean_abs_m");
  s.y_mean_abs_m = number(j, p + "/y_mean_abs_m");
  s.theta_mean_abs_deg = number(j, p + "/theta_mean_abs_deg");
  s.xy_mean_m = number(j, p + "/xy_mean_m");
  s.x_rms_m = number(j, p + "/x_rms_m");
  s.y_rms_m = number(j, p + "/y_rms_m");
  s.theta_rms_deg = number(j, p + "/theta_rms_deg");
  s.x_mean_m = number(j, p + "/x_mean_m");
  s.y_mean_m = number(j, p + "/y_mean_m");
  s.theta_mean_deg = number(j, p + "/theta_mean_deg");
  s.xy_p95_m = number(j, p + "/xy_p95_m");
  s.xy_max_m = number(j, p + "/xy_max_m");
  s.theta_p95_deg = number(j, p + "/theta_p95_deg");
  s.theta_max_deg = number(j, p + "/theta_max_deg");
  s.xy_mean_offset_removed_m = number(j, p + "/xy_mean_offset_removed_m");
  return s;
}

}  // namespace

std::string results_csv_header() {
  return "experiment_trial,method,scenario,subject,ground,seed,speed_mps,segment,kind,samples,"
         "x_mean_abs_m,y_mean_abs_m,theta_mean_abs_deg,xy_mean_m,x_rms_m,y_rms_m,theta_rms_deg,"
         "mean_speed_mps,left_leg_rate,right_leg_rate,events,realtime_factor,"
         // The tails and transients (docs/metrics.md): per row, then per trial.
         "x_mean_m,y_mean_m,theta_mean_deg,xy_p95_m,xy_max_m,theta_p95_deg,theta_max_deg,"
         "xy_mean_offset_removed_m,never_acquired,time_to_acquire_s,user_lost,stops,stumbles,"
         "max_overshoot_m,max_recovery_s,not_recovered\n";
}

void rows_from_summary(const json& j, CollectedTrial& c) {
  const double nan = std::nan("");
  const std::string method = text(j, "/method"), scenario = text(j, "/scenario");
  const std::string subject = text(j, "/subject"), ground = text(j, "/ground");
  const std::uint64_t seed = count(j, "/seed");
  const double mean_speed_mps = number(j, "/mean_speed_mps");
  const double left_leg_rate = number(j, "/detection/left_leg_rate");
  const double right_leg_rate = number(j, "/detection/right_leg_rate");
  const std::size_t events = array(j, "/safety/events").size();
  const double realtime_factor = number(j, "/timing/realtime_factor");
  // No following trial (the bench tests): acquisition, users lost and transients are null.
  const bool follows = !at(j, "/never_acquired").is_null();
  const bool acquired = follows && at(j, "/never_acquired") == false;
  const double time_to_acquire_s = follows && acquired ? number(j, "/time_to_acquire_s") : nan;
  const double user_lost = follows ? static_cast<double>(count(j, "/user_lost/count")) : nan;
  std::uint64_t stops = 0, stumbles = 0, not_recovered = 0;
  double max_overshoot_m = nan, max_recovery_s = nan;
  if (follows) {
    stops = count(j, "/transients/stops");
    stumbles = count(j, "/transients/stumbles");
    not_recovered = count(j, "/transients/not_recovered");
    max_overshoot_m = number(j, "/transients/max_overshoot_m");
    max_recovery_s = number(j, "/transients/max_recovery_s");
  }
  const double speed_mps =
      c.planned.trial.speed_mps > 0 ? c.planned.trial.speed_mps : mean_speed_mps;

  std::string out;
  auto row = [&](const std::string& seg, const char* kind, const ErrorStats& s) {
    out += fmt::format(
        "{},{},{},{},{},{},{:.4f},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:."
        "6g},{:.6g},{:.6g},{},{:.4g}",
        c.planned.trial_index, method, scenario, subject, ground, seed, speed_mps, seg, kind,
        s.samples, s.x_mean_abs_m, s.y_mean_abs_m, s.theta_mean_abs_deg, s.xy_mean_m, s.x_rms_m,
        s.y_rms_m, s.theta_rms_deg, mean_speed_mps, left_leg_rate, right_leg_rate, events,
        realtime_factor);
    out += fmt::format(
        ",{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{:.6g},{},{},{},{:.6g},"
        "{:.6g},{}\n",
        s.x_mean_m, s.y_mean_m, s.theta_mean_deg, s.xy_p95_m, s.xy_max_m, s.theta_p95_deg,
        s.theta_max_deg, s.xy_mean_offset_removed_m, !follows ? "nan" : (acquired ? "0" : "1"),
        time_to_acquire_s, user_lost, stops, stumbles, max_overshoot_m, max_recovery_s,
        not_recovered);
  };
  auto triple = [&](const std::string& seg, const std::string& p) {
    row(seg, "tracking", stats(j, p + "/tracking"));
    row(seg, "tracking_pointfoot", stats(j, p + "/tracking_pointfoot"));
    row(seg, "tracking_self", stats(j, p + "/tracking_self"));
  };
  triple("overall", "");
  const json& segments = array(j, "/segments");
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const std::string p = fmt::format("/segments/{}", i);
    triple(text(j, p + "/name"), p);
  }
  row("overall", "estimation", stats(j, "/estimation"));
  // Test 1: one row per velocity profile, kind "velocity", the mean absolute velocity error
  // (m/s, or rad/s for yaw) in x_mean_abs_m.
  const json& velocity = array(j, "/velocity_tracking");
  for (std::size_t i = 0; i < velocity.size(); ++i) {
    const std::string p = fmt::format("/velocity_tracking/{}", i);
    ErrorStats es;
    es.samples = static_cast<std::size_t>(count(j, p + "/samples"));
    es.x_mean_abs_m = number(j, p + "/mean_abs_error");
    es.y_mean_abs_m = es.theta_mean_abs_deg = es.xy_mean_m = nan;
    es.x_rms_m = es.y_rms_m = es.theta_rms_deg = nan;
    es.x_mean_m = es.y_mean_m = es.theta_mean_deg = es.xy_mean_offset_removed_m = nan;
    es.xy_p95_m = es.xy_max_m = es.theta_p95_deg = es.theta_max_deg = nan;
    row(fmt::format("{}-{:g}-{:g}Hz", text(j, p + "/axis"), number(j, p + "/amplitude"),
                    number(j, p + "/frequency_hz")),
        "velocity", es);
  }
  const ErrorStats tracking = stats(j, "/tracking");
  const ErrorStats self = stats(j, "/tracking_self");
  c.progress = fmt::format(
      "tracking |xy| {:.1f} mm, self x {:.1f} y {:.1f} mm theta {:.1f} deg ({:.0f}x real time)",
      1000 * tracking.xy_mean_m, 1000 * self.x_mean_abs_m, 1000 * self.y_mean_abs_m,
      self.theta_mean_abs_deg, realtime_factor);
  c.rows = std::move(out);
  c.tracking = tracking;
}

json read_trial_summary(const std::filesystem::path& path, const PlannedTrial& t) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw SummaryError(fmt::format("{}: cannot read: {}", path.string(), std::strerror(errno)));
  std::ostringstream ss;
  ss << in.rdbuf();
  json j = json::parse(ss.str(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded())
    throw SummaryError(
        fmt::format("{}: not JSON (a trial cut off while writing it?)", path.string()));
  if (!j.is_object()) throw SummaryError(fmt::format("{}: not a JSON object", path.string()));
  try {
    auto expect = [&](const char* key, const std::string& got, const std::string& planned) {
      if (got != planned)
        throw SummaryError(fmt::format(
            "/{}: '{}', the plan's trial has '{}' (collected with other options than planned?)",
            key, got, planned));
    };
    expect("subject", text(j, "/subject"), t.trial.subject);
    expect("ground", text(j, "/ground"), t.trial.ground);
    expect("method", text(j, "/method"), t.method);
    expect("seed", std::to_string(count(j, "/seed")), std::to_string(t.trial.seed));
    if (const json& v = at(j, "/interrupted"); v != false)
      throw SummaryError("/interrupted: the trial was stopped before its end (run it again)");
  } catch (const SummaryError& e) {
    throw SummaryError(fmt::format("{}: {}", path.string(), e.what()));
  }
  return j;
}

void write_results_csv(const std::filesystem::path& path,
                       const std::vector<CollectedTrial>& trials) {
  std::ofstream out(path);
  out << results_csv_header();
  for (const CollectedTrial& c : trials)
    if (c.error.empty()) out << c.rows;
  out.close();  // the bytes reach the file here: a failure is a failed command (exit 1)
  if (!out)
    throw std::runtime_error(
        fmt::format("cannot write {}: {}", path.string(), std::strerror(errno)));
}

}  // namespace canefollow
