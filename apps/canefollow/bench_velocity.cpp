#include "bench_velocity.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "canefollow/sim/world.hpp"
#include "mcap_recorder.hpp"
#include "trial_output.hpp"

namespace canefollow {

namespace {

/// The profile segment's axis of a body twist (vx, vy, wz).
double along(sim::BenchVelocitySegment::Axis axis, const Vec3& v) {
  return axis == sim::BenchVelocitySegment::Axis::kX   ? v.x()
         : axis == sim::BenchVelocitySegment::Axis::kY ? v.y()
                                                       : v.z();
}

}  // namespace

VelocityBench::VelocityBench(const Config& cfg, const sim::SimWorld& world, TrialWriter* writer)
    : cfg_(cfg),
      world_(world),
      writer_(writer),
      ik_(cfg.base),
      segments_(world.scenario().bench_velocity.size()) {}

WheelCommand VelocityBench::command(double t_s, const TickRecord& /*record*/) {
  v_profile_ = world_.bench_command(t_s);
  sent_ = ik_.saturate(BodyTwist{v_profile_.x(), v_profile_.y(), v_profile_.z()},
                       cfg_.base.max_wheel_radps);
  for (std::size_t i = 0; i < 4; ++i) wheels_.w_radps[i] = sent_.wheels[i];
  wheels_.enable = true;
  wheels_.estop = false;
  wheels_.timeout_ms = static_cast<std::uint16_t>(cfg_.base.command_timeout_ms);
  return wheels_;
}

void VelocityBench::on_tick(const TickRecord& rec) {
  const sim::Scenario& sc = world_.scenario();
  const sim::WorldTruth& tr = world_.truth();
  const double t = rec.t_s;
  // Which profile segment is running (the scenario's own timing, as bench_command's).
  double t0 = sc.bench_pause_s;
  for (std::size_t k = 0; k < sc.bench_velocity.size(); ++k) {
    const sim::BenchVelocitySegment& seg = sc.bench_velocity[k];
    const double len = static_cast<double>(seg.cycles) / seg.frequency_hz;
    if (t >= t0 && t < t0 + len)
      segments_[k].add(along(seg.axis, v_profile_ - tr.twist_body), 0, 0);
    t0 += len + sc.bench_pause_s;
  }
  max_speed_mps_ = std::max(max_speed_mps_, std::hypot(sent_.twist.vx_mps, sent_.twist.vy_mps));
  max_true_speed_mps_ =
      std::max(max_true_speed_mps_, std::hypot(tr.twist_body.x(), tr.twist_body.y()));
  ++ticks_;
  t_last_s_ = t;
  last_status_ = rec.status;
  loop_ = rec.loop;
  timing_.add(rec, writer_);
  if (writer_ == nullptr) return;

  // The loop's row (no person: no truth of one, no target to score against) with the command
  // the base was sent and the robot's true pose.
  const double nan = std::nan("");
  LogRow row = loop_log_row(rec, Pose2{nan, nan, nan});
  row.cmd_body = {sent_.twist.vx_mps, sent_.twist.vy_mps, sent_.twist.wz_radps};
  row.cmd_w = wheels_.w_radps;
  row.robot_world = {tr.X_world_body.x, tr.X_world_body.y, tr.X_world_body.theta};
  row.t_world_s = world_.time_s();
  row.t_capture_s = rec.fusion->t_s;
  row.true_phc_capture = {nan, nan, nan};
  row.segment = "bench";
  writer_->write_log(row);
  if (mcap_ != nullptr) mcap_->record(rec, row);
  write_detections(*writer_, rec);
  if (t >= next_flush_s_) {
    writer_->flush();
    next_flush_s_ = t + 1.0;
  }
}

void VelocityBench::fill(TrialResult& r) const {
  r.frames = ticks_;
  r.max_speed_mps = max_speed_mps_;
  r.max_true_speed_mps = max_true_speed_mps_;
  const sim::Scenario& sc = world_.scenario();
  for (std::size_t k = 0; k < sc.bench_velocity.size(); ++k) {
    const sim::BenchVelocitySegment& seg = sc.bench_velocity[k];
    const ErrorStats es = segments_[k].stats();
    // Built, not assigned from a literal: GCC 12's -Wrestrict misfires on that (-O3).
    const std::string axis(seg.axis == sim::BenchVelocitySegment::Axis::kX   ? "x"
                           : seg.axis == sim::BenchVelocitySegment::Axis::kY ? "y"
                                                                             : "yaw");
    // The segment's axis was accumulated as x.
    VelocitySegmentResult v{axis, seg.amplitude, seg.frequency_hz, es.x_mean_abs_m,
                            static_cast<long>(es.samples)};
    r.velocity_tracking.push_back(v);
  }
  r.set_link_and_loop(last_status_, loop_);
  r.timing = timing_.summary();
}

}  // namespace canefollow
