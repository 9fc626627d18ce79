#include "canefollow/sim/sim_base.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "canefollow/backends/status_from_wire.hpp"

namespace canefollow::sim {

namespace {
constexpr std::uint64_t kStepUs = 2000;  // the firmware's 500 Hz loop
}

SimBase::SimBase(const Config& cfg, SimWorld& world, std::uint64_t seed)
    : world_(world),
      link_timeout_s_(cfg.safety.link_timeout_s),
      fault_rng_(static_cast<std::mt19937::result_type>(seed * 40503u + 101u)),
      link_giveup_s_(cfg.safety.link_giveup_s) {
  board_.step(0);
}

bool SimBase::link_stalled(double t_s) const {
  for (const Event& e : world_.scenario().events)
    if (e.type == EventType::kLinkStall && e.active(t_s)) return true;
  return false;
}

double SimBase::corrupt_rate(double t_s) const {
  double rate = 0.0;
  for (const Event& e : world_.scenario().events)
    if (e.type == EventType::kLinkCorrupt && e.active(t_s))
      rate = std::max(rate, e.byte_error_rate);
  return rate;
}

bool SimBase::mcu_in_reset(double t_s) const {
  for (const Event& e : world_.scenario().events)
    if (e.type == EventType::kMcuReset && e.active(t_s)) return true;
  return false;
}

void SimBase::corrupt(std::span<std::uint8_t> bytes, double rate) {
  if (!(rate > 0.0)) return;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uniform_int_distribution<int> bit(0, 7);
  for (std::uint8_t& b : bytes)
    if (u01(fault_rng_) < rate) b = static_cast<std::uint8_t>(b ^ (1u << bit(fault_rng_)));
}

void SimBase::apply_faults(double t_prev_s, double t_s) {
  for (const Event& e : world_.scenario().events) {
    if (e.type == EventType::kMcuReset && e.t_s > t_prev_s && e.t_s <= t_s) board_.power_cycle();
  }
  // A wheel named by a motor_fault event is faulted exactly while one is active.
  std::array<int, 4> named{};
  std::array<bool, 4> active{};
  for (const Event& e : world_.scenario().events) {
    if (e.type != EventType::kMotorFault || e.wheel < 0 || e.wheel > 3) continue;
    named[static_cast<std::size_t>(e.wheel)] = 1;
    active[static_cast<std::size_t>(e.wheel)] =
        active[static_cast<std::size_t>(e.wheel)] || e.active(t_s);
  }
  for (int w = 0; w < 4; ++w)
    if (named[static_cast<std::size_t>(w)] != 0)
      set_motor_fault(w, active[static_cast<std::size_t>(w)]);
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
  ++status_.commands_sent;
  const double t_world_s = static_cast<double>(now_us_) * 1e-6;
  if (link_stalled(t_world_s) || mcu_in_reset(t_world_s)) return;  // the bytes are lost
  corrupt(std::span<std::uint8_t>(frame.data(), n), corrupt_rate(t_world_s));
  board_.receive(std::span<const std::uint8_t>(frame.data(), n), now_us_);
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
  const bool stalled = link_stalled(t_s);
  const double rate = corrupt_rate(t_s);
  // STATUS is stamped with the host's clock (the world's time plus any clock_jump).
  const double t_host_s = t_s + host_clock_offset_s(world_.scenario(), t_s);
  while ((n = board_.transmit(tx_buffer_)) > 0) {
    if (stalled) continue;  // sent into a dead line
    corrupt(std::span<std::uint8_t>(tx_buffer_.data(), n), rate);
    decoder_.feed(std::span<const std::uint8_t>(tx_buffer_.data(), n),
                  [&](const protocol::Message& msg) {
                    if (msg.type != protocol::MsgType::kStatus) return;
                    apply_status(msg.status, t_host_s, status_);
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
    const double t_step_s = static_cast<double>(now_us_) * 1e-6;
    apply_faults(t_step_s - dt_s, t_step_s);
    board_.step(now_us_, !mcu_in_reset(t_step_s));
    world_.step(dt_s, true_wheel_speeds());
    drain_tx(static_cast<double>(now_us_) * 1e-6);
  }
}

BaseStatus SimBase::read(double t_s) {
  status_.link_ok = status_.valid && (t_s - status_.t_received_s) <= link_timeout_s_;
  if (status_.valid && !status_.link_ok) {
    if (!lost_) {
      lost_ = true;
      t_lost_s_ = t_s;
      t_lost_status_s_ = status_.t_received_s;
    }
    if (!gave_up_ && t_s - t_lost_s_ >= link_giveup_s_) {
      gave_up_ = true;
      t_gave_up_s_ = t_s;
    }
  } else {
    lost_ = false;
  }
  return status_;
}

std::string SimBase::loss_report() const {
  if (!gave_up_) return {};
  char text[256];
  std::snprintf(text, sizeof text,
                "the simulated link to the microcontroller was lost at t = %.2f s (last STATUS at "
                "t = %.2f s) and not back within safety.link_giveup_s = %g s (at t = %.2f s); "
                "the wheels were commanded off",
                t_lost_s_, t_lost_status_s_, link_giveup_s_, t_gave_up_s_);
  return text;
}

}  // namespace canefollow::sim
