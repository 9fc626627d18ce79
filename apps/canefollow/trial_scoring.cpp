#include "trial_scoring.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

#include "canefollow/sim/world.hpp"
#include "mcap_recorder.hpp"
#include "trial_output.hpp"

namespace canefollow {

namespace {

std::array<double, 3> arr(const Pose2& p) {
  return {p.x, p.y, p.theta};
}

std::vector<double> stumble_times(const sim::Scenario& sc) {
  std::vector<double> t;
  for (const sim::Event& e : sc.events)
    if (e.type == sim::EventType::kStumble) t.push_back(e.t_s);
  return t;
}

/// A scenario event that hides the person from the cameras is active at t.
bool sensing_event_active(const sim::Scenario& sc, double t_s) {
  for (const sim::Event& e : sc.events) {
    const bool hides = e.type == sim::EventType::kHideTags ||
                       e.type == sim::EventType::kCameraFail ||
                       e.type == sim::EventType::kCameraFreeze;
    if (hides && t_s >= e.t_s && t_s < e.t_s + e.duration_s + 1.0) return true;
  }
  return false;
}

/// The samples an error accumulator keeps for its tails (metrics/error_stats.hpp): every tick
/// of the expected trial and a quarter more, at most 2^20 (2.4 h at 120 Hz, 12 MB; a longer
/// trial keeps a uniform subsample, docs/metrics.md).
std::size_t tail_capacity(double expected_duration_s, double rate_hz) {
  const double ticks = 1.25 * std::max(0.0, expected_duration_s) * rate_hz + 256.0;
  return static_cast<std::size_t>(std::min(ticks, static_cast<double>(std::size_t{1} << 20)));
}

}  // namespace

void TrialObserver::Accumulators::add(const Pose2& target, const sim::WorldTruth& tr,
                                      const Pose2& est) {
  tracking.add(following_error(target, tr.body_pelvis));
  pointfoot.add(following_error(target, tr.body_pointfoot));
  self.add(following_error(target, est));
}

TrialObserver::TrialObserver(const Config& cfg, const sim::SimWorld& world, TrialWriter* writer,
                             bool quiet, double expected_duration_s, const Pose2& scored_target)
    : cfg_(cfg),
      world_(world),
      writer_(writer),
      quiet_(quiet),
      expected_duration_s_(expected_duration_s),
      target_(scored_target),
      overall_(tail_capacity(expected_duration_s, cfg.rate_hz)),
      segments_(world.path().segments().size(),
                Accumulators(tail_capacity(expected_duration_s, cfg.rate_hz))),
      estimation_(tail_capacity(expected_duration_s, cfg.rate_hz)),
      transients_(TransientParams{}, stumble_times(world.scenario())),
      timing_(tail_capacity(expected_duration_s, cfg.rate_hz)) {}

void TrialObserver::on_tick(const TickRecord& rec) {
  const sim::WorldTruth& tr = world_.truth();
  const FusionOutput& fu = *rec.fusion;
  const TickCommand& cmd = *rec.command;
  if (tr.person_present) remember_pointfoot(rec.t_s, tr.body_pointfoot);
  // The truth the raw estimate is scored against (and logged as true_phc_capture_*).
  const Pose2 truth_capture = tr.person_present ? pointfoot_at(fu.t_s) : kNanPose2;
  ++frames_;
  const bool left_seen = fu.leg(Leg::kLeft).n_used > 0;
  const bool right_seen = fu.leg(Leg::kRight).n_used > 0;
  left_seen_ += left_seen ? 1 : 0;
  right_seen_ += right_seen ? 1 : 0;

  // Scored ticks: the person is on the path, from their first step to the end of the path
  // (the paper's trials ran from A to D). The log's `scored` column marks them.
  const sim::Scenario& sc = world_.scenario();
  const bool walk = sc.kind == sim::ScenarioKind::kWalk;
  const bool scored = tr.person_present && rec.t_s >= sc.start_delay_s &&
                      (!walk || tr.distance_m < world_.path().length_m() - 1e-3);
  if (scored) {
    overall_.add(target_, tr, rec.est_phc);
    if (tr.segment >= 0 && static_cast<std::size_t>(tr.segment) < segments_.size())
      segments_[static_cast<std::size_t>(tr.segment)].add(target_, tr, rec.est_phc);
    estimation_.add(truth_capture.x - fu.P_hc_raw.x, truth_capture.y - fu.P_hc_raw.y,
                    wrap_angle(truth_capture.theta - fu.P_hc_raw.theta));
    if (!have_first_) {
      first_distance_m_ = tr.distance_m;
      t_first_s_ = rec.t_s;
      have_first_ = true;
    }
    last_distance_m_ = tr.distance_m;
    t_last_s_ = rec.t_s;
  }

  // Safety: the commanded body motion (what the limits bound) and the true motion.
  const double speed = std::hypot(cmd.cmd_body.vx_mps, cmd.cmd_body.vy_mps);
  max_speed_ = std::max(max_speed_, speed);
  max_wz_ = std::max(max_wz_, std::abs(cmd.cmd_body.wz_radps));
  // A cut (e-stop, fault, lost link: the wheels disabled, the microcontroller brakes them)
  // is not a commanded acceleration: only steps to an enabled command count. After a
  // resync (a watchdog trip, a loop stall) the step counts from the measured motion the
  // limiter restarted from, where the wheels were.
  if (cmd.resynced) prev_cmd_ = cmd.resync_body;
  if (have_prev_cmd_ && cmd.enable) {
    const double dt = rec.t_s - t_prev_;
    if (dt > 0.0) {
      const double a = std::hypot(cmd.cmd_body.vx_mps - prev_cmd_.vx_mps,
                                  cmd.cmd_body.vy_mps - prev_cmd_.vy_mps) /
                       dt;
      max_accel_ = std::max(max_accel_, a);
    }
  }
  prev_cmd_ = cmd.cmd_body;
  t_prev_ = rec.t_s;
  have_prev_cmd_ = true;
  max_true_speed_ = std::max(max_true_speed_, std::hypot(tr.twist_body.x(), tr.twist_body.y()));
  if (cmd.has_event) {
    events_.push_back(
        {cmd.event.t_s, to_string(cmd.event.from), to_string(cmd.event.to), cmd.event.cause});
    if (tr.person_present && cmd.event.cause != nullptr &&
        std::string_view(cmd.event.cause) == "person lost") {
      if (sensing_event_active(sc, world_.time_s())) {
        ++user_lost_sensing_;
      } else {
        user_lost_t_s_.push_back(cmd.event.t_s);
      }
    }
  }
  if (!acquired_ && cmd.state == SafetyState::kFollowing) {
    acquired_ = true;
    t_acquired_s_ = rec.t_s;
  }
  // Stops and stumbles, from the truth, once the person has been acquired (world frame).
  if (acquired_ && tr.person_present) {
    const Pose2& r = tr.X_world_body;
    const double c = std::cos(r.theta), s = std::sin(r.theta);
    TransientTick k;
    k.t_s = world_.time_s();
    k.person_speed_mps = tr.person_speed_mps;
    k.p_world_target =
        Vec2(r.x + c * target_.x - s * target_.y, r.y + s * target_.x + c * target_.y);
    k.X_world_pelvis = tr.X_world_pelvis;
    const Pose2 e = following_error(target_, tr.body_pelvis);
    k.err_xy_m = std::hypot(e.x, e.y);
    transients_.add(k);
  }
  record_health(rec);
  last_status_ = rec.status;
  loop_ = rec.loop;
  timing_.add(rec, writer_);

  if (writer_ != nullptr) write_rows(rec, tr, truth_capture, scored);
  if (!quiet_ && rec.t_s >= next_progress_s_) {
    next_progress_s_ += 10.0;
    fmt::print(stderr, "\r  t = {:6.1f} s of ~{:.0f} s, {:5.1f} m, state {:10s}", rec.t_s,
               expected_duration_s_, tr.distance_m, to_string(cmd.state));
    std::fflush(stderr);
  }
}

void TrialObserver::fill(TrialResult& r) const {
  r.overall = overall_.stats();
  const auto& segs = world_.path().segments();
  for (std::size_t i = 0; i < segs.size(); ++i)
    r.segments.push_back({segs[i].name, segments_[i].stats()});
  r.estimation = estimation_.stats();
  r.frames = frames_;
  r.left_leg_rate =
      frames_ > 0 ? static_cast<double>(left_seen_) / static_cast<double>(frames_) : 0.0;
  r.right_leg_rate =
      frames_ > 0 ? static_cast<double>(right_seen_) / static_cast<double>(frames_) : 0.0;
  r.distance_m = have_first_ ? last_distance_m_ - first_distance_m_ : 0.0;
  r.mean_speed_mps =
      have_first_ && t_last_s_ > t_first_s_ ? r.distance_m / (t_last_s_ - t_first_s_) : 0.0;
  r.max_speed_mps = max_speed_;
  r.max_accel_mps2 = max_accel_;
  r.max_wz_radps = max_wz_;
  r.max_true_speed_mps = max_true_speed_;
  r.events = events_;
  r.health_events = health_events_;
  r.cameras = cameras_;
  r.acquired = acquired_;
  r.time_to_acquire_s = t_acquired_s_;
  for (const TransientEvent& e : transients_.events())
    r.transients.push_back(
        {to_string(e.kind), e.t_s, e.overshoot_m, e.t_overshoot_s, e.recovery_s});
  r.transient_summary = summarize(transients_.events());
  r.user_lost_t_s = user_lost_t_s_;
  r.user_lost_sensing_events = user_lost_sensing_;
  r.set_link_and_loop(last_status_, loop_);
  r.timing = timing_.summary();
}

// Camera health: the events (on stderr as they come, overwriting the progress line) and
// each camera's counts so far.
void TrialObserver::record_health(const TickRecord& rec) {
  for (const CameraHealthEvent& e : rec.health_events) {
    const std::size_t i = static_cast<std::size_t>(e.camera);
    const std::string message = describe(e, i < cfg_.cameras.size() ? cfg_.cameras[i].name : "?");
    health_events_.push_back(
        {e.t_s, e.camera, to_string(e.kind), e.recovered, e.duration_s, message});
    if (!quiet_) fmt::print(stderr, "\r  t = {:6.2f} s: health: {:<50s}\n", e.t_s, message);
  }
  cameras_.resize(rec.camera_health.size());
  for (std::size_t i = 0; i < cameras_.size(); ++i) {
    const CameraHealthStatus& st = rec.camera_health[i];
    CameraHealthRecord& c = cameras_[i];
    if (c.name.empty() && i < cfg_.cameras.size()) c.name = cfg_.cameras[i].name;
    c.frames = st.frames;
    c.detections = st.detections;
    c.ticks_leg_in_view = st.ticks_leg_in_view;
    c.healthy = st.frames_ok && st.tags_ok;
  }
}

// The raw estimate describes the world at the frames' capture time, 20-30 ms before the
// tick (spec/simulation.md: capture-to-processing latency): it is scored against the truth
// of that time, interpolated between the ticks around it (a swinging calf moves 6 cm in
// 20 ms). A ring of the last ticks' truths, constant memory.
void TrialObserver::remember_pointfoot(double t_s, const Pose2& p) {
  history_[history_next_] = {t_s, p};
  history_next_ = (history_next_ + 1) % history_.size();
  history_size_ = std::min(history_size_ + 1, history_.size());
}
Pose2 TrialObserver::pointfoot_at(double t_s) const {
  if (history_size_ == 0) return kNanPose2;
  const std::size_t n = history_.size();
  const std::size_t newest = (history_next_ + n - 1) % n;
  // Walk back from the newest tick to the first one at or before t_s.
  for (std::size_t k = 0; k < history_size_; ++k) {
    const std::size_t i = (newest + n - k) % n;
    if (history_[i].first <= t_s) {
      if (k == 0) return history_[i].second;
      const auto& a = history_[i];
      const auto& b = history_[(i + 1) % n];
      const double u = b.first > a.first ? (t_s - a.first) / (b.first - a.first) : 0.0;
      return {a.second.x + u * (b.second.x - a.second.x),
              a.second.y + u * (b.second.y - a.second.y),
              wrap_angle(a.second.theta + u * wrap_angle(b.second.theta - a.second.theta))};
    }
  }
  return history_[(newest + n - (history_size_ - 1)) % n].second;  // older than the ring
}

void TrialObserver::write_rows(const TickRecord& rec, const sim::WorldTruth& tr,
                               const Pose2& truth_capture, bool scored) {
  LogRow row = loop_log_row(rec, target_);
  if (tr.person_present) {
    row.true_body = arr(tr.body_pelvis);
    row.true_phc = arr(tr.body_pointfoot);
    row.true_left = arr(tr.body_legs[0]);
    row.true_right = arr(tr.body_legs[1]);
    row.err = arr(following_error(target_, tr.body_pelvis));
    row.person_world = arr(tr.X_world_pelvis);
  }
  row.robot_world = arr(tr.X_world_body);
  row.t_world_s = world_.time_s();
  row.t_capture_s = rec.fusion->t_s;
  row.true_phc_capture = arr(truth_capture);
  row.segment = tr.person_present ? tr.segment_name : "";
  row.scored = scored;
  writer_->write_log(row);
  if (mcap_ != nullptr) mcap_->record(rec, row);

  write_detections(*writer_, rec);
  if (rec.t_s >= next_flush_s_) {
    writer_->flush();
    next_flush_s_ = rec.t_s + 1.0;
  }
}

}  // namespace canefollow
