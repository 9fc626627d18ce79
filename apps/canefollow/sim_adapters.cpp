#include "sim_adapters.hpp"

#include <algorithm>
#include <cstddef>

#include "canefollow/backends/serial_base.hpp"
#include "canefollow/firmware/config.hpp"
#include "canefollow/firmware/ramp.hpp"
#include "canefollow/sim/image_cameras.hpp"
#include "canefollow/sim/sim_base.hpp"
#include "canefollow/sim/world.hpp"

namespace canefollow {

double SimClock::now_s() const {
  return t_s_ + sim::host_clock_offset_s(scenario_, t_s_);
}

void SimClock::sleep_until(double t_s) {
  double t_world_s = t_s - sim::host_clock_offset_s(scenario_, t_s_);
  if (t_world_s > t_s_) {
    for (const sim::Event& e : scenario_.events)
      if (e.type == sim::EventType::kLoopStall && e.t_s > t_s_ && e.t_s <= t_world_s)
        t_world_s += e.duration_s;
    base_.advance_to(t_world_s);
    t_s_ = t_world_s;
  }
}

void SerialPacedClock::sleep_until(double t_s) {
  constexpr double kStepS = 0.002;
  const double brake_step_radps =
      static_cast<double>(firmware::FirmwareConfig{}.watchdog_decel_radps2) * kStepS;
  while (t_world_s_ + kStepS <= t_s + 1e-12) {
    const BaseStatus st = base_.read(t_world_s_);
    if (st.link_ok) {
      for (std::size_t i = 0; i < 4; ++i) w_radps_[i] = st.w_meas_radps[i];
    } else {
      firmware::ramp_toward_rest(w_radps_, brake_step_radps);
    }
    world_.step(kStepS, w_radps_);
    t_world_s_ += kStepS;
  }
  steady_.sleep_until(t_s);
  // The loop runs at the real time it wakes (later than t_s on a loaded machine), so it
  // sees, counts and acts on its own lateness (run_following); the world catches up on the
  // next sleep.
  t_s_ = std::max(t_s, steady_.now_s());
}

bool TrialCameras::read(double t_s, std::vector<CameraFrame>& frames) {
  // The cameras run on the world's time; their frames are stamped with the host's clock
  // (ahead of the world's after a clock_jump).
  const sim::Scenario& sc = world_.scenario();
  const double t_world_s = t_s - sim::host_clock_offset_s(sc, world_.time_s());
  if (duration_s_ > 0.0 ? t_world_s > duration_s_ + 1e-9 : world_.done()) return false;
  if (images_ != nullptr) {
    images_->read(t_world_s, world_.scene_history(), frames);
  } else {
    world_.read_cameras(t_world_s, frames);
  }
  for (CameraFrame& f : frames) f.t_capture_s += sim::host_clock_offset_s(sc, f.t_capture_s);
  return true;
}

bool OperatorEvents::read(double t_s, std::vector<CameraFrame>& frames) {
  if (!cameras_.read(t_s, frames)) return false;
  const double t_world_s = world_.time_s();
  estop = sim::operator_estop_at(world_.scenario(), t_world_s) ? 1 : 0;
  if (sim::operator_reset_in(world_.scenario(), t_prev_s_, t_world_s)) reset = 1;
  t_prev_s_ = t_world_s;
  return true;
}

}  // namespace canefollow
