#include "canefollow/runtime/following_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "canefollow/perception/pose.hpp"
#include "canefollow/runtime/tick_aligner.hpp"

namespace canefollow {

double wall_now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

FollowingLoop::FollowingLoop(const Config& cfg)
    : cfg_(cfg),
      frame_detector_(cfg),
      fusion_(cfg),
      pipeline_(cfg),
      estimator_(cfg),
      kinematics_(cfg.base),
      health_(cfg) {
  detections_.reserve(64);
  poses_.reserve(64);
  camera_capture_s_.assign(cfg.cameras.size(), -std::numeric_limits<double>::infinity());
  camera_newest_s_ = camera_capture_s_;
  leg_tag_z_m_.fill(kNan);
}

const TickRecord& FollowingLoop::tick(double t_s, std::span<const CameraFrame> frames,
                                      const BaseStatus& status, const TickInputs& inputs) {
  // Perception: detections in raw pixels from every frame (running the detector on images).
  detections_.clear();
  double newest_capture_s = -1.0;
  oldest_capture_s_ = earliest_arrival_s_ = kNan;
  const double wall_detect_s = wall_now_s();
  frame_detector_.detect(t_s, latency_estimate_s_, frames, camera_capture_s_);
  const double wall_detected_s = wall_now_s();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const CameraFrame& frame = frames[i];
    // A frame no newer than its camera's frames of earlier ticks (a frozen driver repeating
    // its last frame) is no new sighting: skipped, so a frozen camera is one that delivers
    // nothing.
    if (frame.camera >= 0 && static_cast<std::size_t>(frame.camera) < camera_capture_s_.size()) {
      const auto c = static_cast<std::size_t>(frame.camera);
      if (frame.t_capture_s <= camera_capture_s_[c]) continue;
      camera_newest_s_[c] = std::max(camera_newest_s_[c], frame.t_capture_s);
    }
    newest_capture_s = std::max(newest_capture_s, frame.t_capture_s);
    // fmin keeps the number when the other is NaN (the first frame); a frame without an
    // arrival time arrived when the loop read it.
    oldest_capture_s_ = std::fmin(oldest_capture_s_, frame.t_capture_s);
    earliest_arrival_s_ =
        std::fmin(earliest_arrival_s_, std::isnan(frame.t_arrival_s) ? t_s : frame.t_arrival_s);
    const std::size_t n_before = detections_.size();
    if (frame.has_image) {
      for (TagDetection d : frame_detector_.detections(i)) {
        d.camera = frame.camera;
        detections_.push_back(d);
      }
    } else {
      detections_.insert(detections_.end(), frame.detections.begin(), frame.detections.end());
    }
    health_.add_frame(frame.camera, static_cast<int>(detections_.size() - n_before));
  }
  std::copy(camera_newest_s_.begin(), camera_newest_s_.end(), camera_capture_s_.begin());
  const double wall_pose_s = wall_now_s();
  poses_.clear();
  for (const TagDetection& d : detections_) {
    if (d.camera < 0 || d.camera >= static_cast<int>(cfg_.cameras.size())) continue;
    poses_.push_back(
        solve_tag_pose(d, cfg_.cameras[static_cast<std::size_t>(d.camera)], cfg_.tags.size_m));
  }
  const double wall_posed_s = wall_now_s();

  // Fusion runs at the capture time of the frames (the estimator's timestamps are those of
  // the world it saw); without frames this tick, at the tick time minus the last latency.
  if (newest_capture_s >= 0.0) {
    latency_estimate_s_ = std::max(0.0, t_s - newest_capture_s);
    last_capture_s_ = newest_capture_s;
  }
  double t_estimate_s = newest_capture_s >= 0.0 ? newest_capture_s : t_s - latency_estimate_s_;
  t_estimate_s = std::max(t_estimate_s, last_capture_s_);
  // Wheel odometry from the measured wheel speeds (eq. 12's least-squares inverse), first:
  // the fusion and the tracker need the robot's pose at the capture time.
  WheelSpeeds w_meas{};
  for (std::size_t i = 0; i < 4; ++i) w_meas[i] = status.w_meas_radps[i];
  // A lost link's STATUS is stale (the wheel speeds before the silence) while the MCU brakes
  // the wheels: integrating it would drive the odometry, and the person's track in the odom
  // frame, on by a phantom motion. Without a live STATUS the robot counts as still.
  const BodyTwist twist_meas =
      status.valid && status.link_ok ? kinematics_.forward(w_meas) : BodyTwist{};
  odometry_.integrate(t_s, twist_meas);

  const Pose2 X_odom_body_capture = odometry_.pose_at(t_estimate_s);
  const FusionOutput& fused = fusion_.update(t_estimate_s, poses_, &X_odom_body_capture);

  // Camera health: the legs at the height of their newest used tag, and whether this tick
  // fixed them (a camera whose view holds a leg that other cameras track should see tags).
  for (const DetectionRecord& d : fused.detections) {
    if (d.used && d.leg != Leg::kNone)
      leg_tag_z_m_[static_cast<std::size_t>(d.leg)] = d.X_body_tag.translation().z();
  }
  frame_detector_.observe(t_estimate_s, fused, leg_tag_z_m_, twist_meas,
                          fusion_.switches().legs_in_odom);
  std::array<LegObservation, 2> legs_seen{};
  for (std::size_t k = 0; k < legs_seen.size(); ++k) {
    const LegEstimate& leg = fused.legs[k];
    legs_seen[k].p_body = Vec3(leg.z.x, leg.z.y, leg_tag_z_m_[k]);
    legs_seen[k].yaw_rad = leg.z.theta;
    legs_seen[k].detected = leg.n_used > 0;
  }
  const std::span<const CameraHealthEvent> health_events = health_.update(t_s, legs_seen);

  // The estimate the controller acts on (libs/fusion person_estimate.hpp).
  const PersonEstimate person = estimator_.update(
      t_s, t_estimate_s, newest_capture_s >= 0.0, fused, fusion_.switches().legs_in_odom,
      RobotMotion{X_odom_body_capture, odometry_.pose(), twist_meas});
  const Pose2 est = person.P_body_person;
  const Vec3 rate = person.rate_body;

  // Control: estimate to wheel command (no allocation, no exceptions from here on).
  ControlInputs in;
  in.est_phc = est;
  in.phc_rate_body = {rate.x(), rate.y(), rate.z()};
  in.robot_twist_meas = twist_meas;
  in.left_seen = fused.leg(Leg::kLeft).n_used > 0;
  // Bench Test 2 has one tag for the whole person: seeing it is seeing the person.
  in.right_seen = cfg_.fusion.single_leg ? in.left_seen : fused.leg(Leg::kRight).n_used > 0;
  in.operator_estop = inputs.operator_estop;
  in.operator_reset = inputs.operator_reset;
  in.loop_stalled = inputs.stalled;
  in.base = status;
  const double dt_s = started_ ? std::clamp(t_s - t_prev_s_, 1e-4, 0.1) : cfg_.dt_s();
  started_ = true;
  t_prev_s_ = t_s;
  const double wall_control_s = wall_now_s();
  command_ = pipeline_.step(t_s, dt_s, in);
  const double wall_controlled_s = wall_now_s();

  record_.t_s = t_s;
  record_.t_estimate_s = t_estimate_s;
  record_.frames = static_cast<int>(frames.size());
  record_.detections = static_cast<int>(detections_.size());
  record_.fusion = &fused;
  record_.poses = poses_;
  record_.est_phc = est;
  record_.est_rate_body = rate;
  record_.X_odom_body = odometry_.pose();
  record_.command = &command_;
  record_.status = status;
  record_.health_events = health_events;
  record_.camera_health = health_.status();
  ++stats_.ticks;
  stats_.overruns += inputs.overrun ? 1 : 0;
  stats_.stalls += inputs.stalled ? 1 : 0;
  if (inputs.late_s > stats_.max_late_s) stats_.max_late_s = inputs.late_s;
  record_.late_s = inputs.late_s;
  record_.overrun = inputs.overrun;
  record_.loop = stats_;
  TickTiming& timing = record_.timing;
  timing = TickTiming{};
  timing.detect_s = wall_detected_s - wall_detect_s;
  timing.pose_s = wall_posed_s - wall_pose_s;
  timing.fuse_s = wall_control_s - wall_posed_s;
  timing.control_s = wall_controlled_s - wall_control_s;
  WheelCommand& wc = record_.wheel_command;
  for (std::size_t i = 0; i < 4; ++i) wc.w_radps[i] = command_.w_radps[i];
  wc.enable = command_.enable;
  wc.estop = command_.estop;
  wc.timeout_ms = static_cast<std::uint16_t>(cfg_.base.command_timeout_ms);
  return record_;
}

const TickRecord& FollowingLoop::finish_tick(double read_s, double write_s, double total_s,
                                             double t_written_s, double t_sched_s) {
  TickTiming& timing = record_.timing;
  timing.read_s = read_s;
  timing.write_s = write_s;
  timing.total_s = total_s;
  timing.capture_to_command_s = t_written_s - oldest_capture_s_;  // NaN without a frame
  timing.arrival_to_command_s = t_written_s - earliest_arrival_s_;
  timing.deadline_miss = t_written_s - t_sched_s > cfg_.dt_s();
  stats_.deadline_misses += timing.deadline_miss ? 1 : 0;
  record_.loop = stats_;
  return record_;
}

long run_following(Clock& clock, CameraSource& cameras, BaseBackend& base, FollowingLoop& loop,
                   TickObserver& observer, const RunLimits& limits) {
  const double dt_s = loop.config().dt_s();
  // The MCU's watchdog timeout (protocol.md: 0 means the default, 100 ms).
  const int timeout_ms = loop.config().base.command_timeout_ms;
  const double stall_s = (timeout_ms > 0 ? timeout_ms : 100) * 1e-3;
  std::vector<CameraFrame> frames;
  frames.reserve(8);
  long ticks = 0;
  long slot = 0;  // the schedule's period index: t0 + slot dt + phase
  const double t0_s = clock.now_s();
  TickAligner aligner(dt_s);
  double phase_s = 0.0;  // added to the tick schedule by the aligner
  double t_prev_s = 0.0;
  for (;;) {
    const double t_sched_s = t0_s + static_cast<double>(slot) * dt_s + phase_s;
    if (limits.duration_s > 0.0 && t_sched_s - t0_s > limits.duration_s + 1e-9) break;
    if (limits.stop_flag != nullptr && *limits.stop_flag != 0) break;
    clock.sleep_until(t_sched_s);
    // The tick runs at the time it really wakes (the scheduled one, or later on a loaded
    // machine); a clock that reads earlier than the schedule is taken at the schedule.
    const double now_s = clock.now_s();
    const double t_s = now_s > t_sched_s ? now_s : t_sched_s;
    TickInputs in;
    in.late_s = t_s - t_sched_s;
    in.overrun = in.late_s > dt_s;
    in.stalled = ticks > 0 && t_s - t_prev_s > stall_s;
    const double wall_read_s = wall_now_s();
    if (!cameras.read(t_s, frames)) break;
    const BaseStatus status = base.read(t_s);
    const double wall_tick_s = wall_now_s();
    in.operator_estop = limits.estop_flag != nullptr && *limits.estop_flag != 0;
    if (limits.reset_flag != nullptr && *limits.reset_flag != 0) {
      *limits.reset_flag = 0;
      in.operator_reset = true;
    }
    const TickRecord& record = loop.tick(t_s, frames, status, in);
    if (loop.config().align_ticks_to_frames) phase_s += aligner.observe(frames, t_s);
    const double wall_write_s = wall_now_s();
    if (limits.hold_still) {
      WheelCommand hold;
      hold.timeout_ms = record.wheel_command.timeout_ms;
      base.write(t_s, hold);
    } else if (limits.command_source != nullptr) {
      base.write(t_s, limits.command_source->command(t_s, record));
    } else {
      base.write(t_s, record.wheel_command);
    }
    const double wall_written_s = wall_now_s();
    // The write's time on the loop's clock (a simulated clock stands still within a tick).
    const double t_written_s = std::max(clock.now_s(), t_s);
    observer.on_tick(loop.finish_tick(wall_tick_s - wall_read_s, wall_written_s - wall_write_s,
                                      wall_written_s - wall_read_s, t_written_s, t_sched_s));
    ++ticks;
    t_prev_s = t_s;
    // The next slot; after an overrun, the first boundary after now (the missed ones are
    // dropped, not run back to back).
    ++slot;
    if (in.overrun) {
      const double behind = std::floor((t_s - t0_s - phase_s) / dt_s) + 1.0;
      if (behind > static_cast<double>(slot)) slot = static_cast<long>(behind);
    }
  }
  // Leave the wheels braked: enable cleared (the MCU holds them at zero).
  WheelCommand stop;
  stop.enable = false;
  stop.timeout_ms = static_cast<std::uint16_t>(loop.config().base.command_timeout_ms);
  base.write(clock.now_s(), stop);
  return ticks;
}

}  // namespace canefollow
