#include "canefollow/sim/sim_base.hpp"

#include <cmath>

#include "canefollow/backends/status_from_wire.hpp"

namespace canefollow::sim {

namespace {
constexpr std::uint64_t kStepUs = 2000;  // the firmware's 500 Hz loop
}

SimBase::SimBase(const Config& cfg, SimWorld& world, std::uint64_t /*seed*/)
    : world_(world), link_timeout_s_(cfg.safety.link_timeout_s) {
  board_.step(0);
}

void SimBase::set_motor_fault(int wheel, bool fault) {
  if (wheel < 0 || wheel > 3) return;
  board_.motor_of(static_cast<firmware::Wheel>(wheel)).set_fault(fault);
}

WheelSpeeds SimBase::true_wheel_speeds() const {
  WheelSpeeds w{};
  for (int i = 0; i < 4; ++i)
    w[static_cast<std::size_t>(i)] = board_.wheel_speed_radps(static_cast<firmware::Wheel>(i));
  return w;
}

void SimBase::write(double /*t_s*/, const WheelCommand& cmd) {
  protocol::WheelCmd m;
  for (std::size_t i = 0; i < 4; ++i) {
    const double w = cmd.w_radps[i];
    m.w_radps[i] = std::isfinite(w) ? static_cast<float>(w) : 0.0f;
  }
  m.flags = static_cast<std::uint16_t>((cmd.enable ? protocol::kCmdFlagEnable : 0u) |
                                       (cmd.estop ? protocol::kCmdFlagEstop : 0u));
  m.timeout_ms = cmd.timeout_ms;
  std::array<std::uint8_t, protocol::kMaxWireFrameSize> frame{};
  const std::size_t n = protocol::encode_frame(m, tx_seq_++, frame);
  board_.receive(std::span<const std::uint8_t>(frame.data(), n), now_us_);
  ++status_.commands_sent;
}

void SimBase::apply_load(double dt_s) {
  // The environment's torque on each wheel (grade, rolling resistance, handle) acts like a
  // current offset of T / k_t on the first-order plant: tau dw/dt = K (i - T/k_t) - w.
  const WheelSpeeds& load = world_.wheel_load_torque_nm();
  for (int i = 0; i < 4; ++i) {
    const auto wheel = static_cast<firmware::Wheel>(i);
    auto& motor = board_.motor_of(wheel);
    const double sign = board_.core().config().wheels[static_cast<std::size_t>(i)].sign;
    const double di_a = load[static_cast<std::size_t>(i)] / kM3508TorquePerAmpNm;
    const double dw = plant_.gain_wheel_radps_per_a * di_a * (1.0 - std::exp(-dt_s / plant_.tau_s));
    // A load torque positive "turning the wheel forward" speeds the wheel up (eq. 12 sign).
    motor.set_wheel_speed_radps(motor.wheel_speed_radps() + sign * dw);
  }
}

void SimBase::drain_tx(double t_s) {
  std::size_t n;
  while ((n = board_.transmit(tx_buffer_)) > 0) {
    decoder_.feed(std::span<const std::uint8_t>(tx_buffer_.data(), n),
                  [&](const protocol::Message& msg) {
                    if (msg.type != protocol::MsgType::kStatus) return;
                    apply_status(msg.status, t_s, status_);
                    status_.rx_errors = msg.status.rx_errors;
                  });
  }
  status_.host_rx_errors = decoder_.stats().dropped_total();
  status_.host_lost_frames = decoder_.stats().lost_frames;
}

void SimBase::advance_to(double t_s) {
  const auto target_us = static_cast<std::uint64_t>(std::llround(t_s * 1e6));
  while (now_us_ + kStepUs <= target_us) {
    now_us_ += kStepUs;
    const double dt_s = static_cast<double>(kStepUs) * 1e-6;
    const Vec3& f = world_.handle_force_n();
    board_.core().set_handle_force_n(
        {static_cast<float>(f.x()), static_cast<float>(f.y()), static_cast<float>(f.z())});
    // The environment's load acts on the wheels before the firmware measures them, so the
    // speed the MCU measures (and holds at zero when braking) is the speed the world sees.
    apply_load(dt_s);
    board_.step(now_us_);
    world_.step(dt_s, true_wheel_speeds());
    drain_tx(static_cast<double>(now_us_) * 1e-6);
  }
}

BaseStatus SimBase::read(double t_s) {
  status_.link_ok = status_.valid && (t_s - status_.t_received_s) <= link_timeout_s_;
  return status_;
}

}  // namespace canefollow::sim
