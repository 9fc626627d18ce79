#pragma once
// The simulated world behind the seam of one trial (spec/simulation.md, "One loop, two
// backends"): the clocks that move the world (simulated time, or real time for a trial whose
// wheels are driven over the serial link), the world's cameras and the scenario's operator
// events on the loop's e-stop and reset flags.
#include <csignal>
#include <vector>

#include "canefollow/backends/camera_source.hpp"
#include "canefollow/kinematics/mecanum.hpp"
#include "canefollow/runtime/clock.hpp"

namespace canefollow {

class SerialBase;
namespace sim {
class SimBase;
class SimWorld;
class ImageCameras;
struct Scenario;
}  // namespace sim

/// Simulated time: sleeping advances the world and the simulated base to the new time. The
/// scenario's host faults act here (docs/scenarios.md): a loop_stall delivers the first tick
/// due at or after its t_s duration_s late (a starved process: the world runs on meanwhile);
/// a clock_jump moves the host clock (now_s and the times sleep_until is given) ahead of the
/// world's.
class SimClock final : public Clock {
 public:
  SimClock(sim::SimBase& base, const sim::Scenario& scenario) : base_(base), scenario_(scenario) {}
  double now_s() const override;
  void sleep_until(double t_s) override;

 private:
  sim::SimBase& base_;
  const sim::Scenario& scenario_;
  double t_s_ = 0.0;  // world time
};

/// Real time for a trial whose wheels are driven over the serial link: the world moves by
/// the wheel speeds the microcontroller reports, stepped at 500 Hz, and the loop is paced by
/// the steady clock. While the link is down (no STATUS within safety.link_timeout_s) the
/// reported speeds are stale: the simulated wheels then brake as the firmware's watchdog
/// would, all four from their last speeds to zero by one common factor at the default
/// FirmwareConfig's watchdog_decel_radps2 (firmware/ramp.hpp, the firmware's own step).
class SerialPacedClock final : public Clock {
 public:
  SerialPacedClock(sim::SimWorld& world, SerialBase& base) : world_(world), base_(base) {}
  double now_s() const override { return t_s_; }
  void sleep_until(double t_s) override;

 private:
  sim::SimWorld& world_;
  SerialBase& base_;
  SteadyClock steady_;
  double t_s_ = 0.0;
  double t_world_s_ = 0.0;
  WheelSpeeds w_radps_{};  // what the world's wheels turn at, rad/s
};

/// The world's cameras (geometric detections, or rendered images when `images` is given),
/// ending after `duration_s` of world time (> 0) or, with 0, when the world is done.
class TrialCameras final : public CameraSource {
 public:
  TrialCameras(sim::SimWorld& world, sim::ImageCameras* images, double duration_s)
      : world_(world), images_(images), duration_s_(duration_s) {}
  bool read(double t_s, std::vector<CameraFrame>& frames) override;

 private:
  sim::SimWorld& world_;
  sim::ImageCameras* images_;
  double duration_s_;
};

/// The scenario's operator events (estop, reset: docs/scenarios.md) on the loop's e-stop and
/// reset flags, at the world's time of each tick: set while the cameras are read, before the
/// tick reads the flags.
class OperatorEvents final : public CameraSource {
 public:
  OperatorEvents(CameraSource& cameras, const sim::SimWorld& world)
      : cameras_(cameras), world_(world) {}
  bool read(double t_s, std::vector<CameraFrame>& frames) override;

  volatile std::sig_atomic_t estop = 0;
  volatile std::sig_atomic_t reset = 0;

 private:
  CameraSource& cameras_;
  const sim::SimWorld& world_;
  double t_prev_s_ = -1.0;  // before the first tick (a reset at t_s = 0 counts)
};

}  // namespace canefollow
