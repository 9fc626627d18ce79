#include "canefollow/firmware/core.hpp"

#include <algorithm>
#include <cmath>

#include "canefollow/firmware/ramp.hpp"

namespace canefollow::firmware {

const char* validate(const FirmwareConfig& c) {
  std::array<bool, kNumWheels> used{};
  for (const WheelMapping& m : c.wheels) {
    if (m.motor_index >= kNumWheels) return "wheels[].motor_index must be in [0, 3]";
    if (used[m.motor_index]) return "wheels[].motor_index must name each motor once";
    used[m.motor_index] = true;
    if (m.sign != 1 && m.sign != -1) return "wheels[].sign must be +1 or -1";
  }
  if (!(c.gear_ratio > 0.0f)) return "gear_ratio must be > 0";
  if (c.control_period_us < 100 || c.control_period_us > 100000) {
    return "control_period_us must be in [100, 100000]";
  }
  if (c.status_divider < 1 || c.status_divider > 1000) return "status_divider must be in [1, 1000]";
  if (!(c.kp_a_per_radps >= 0.0f) || !(c.ki_a_per_rad >= 0.0f)) return "PI gains must be >= 0";
  if (!(c.max_current_a > 0.0f)) return "max_current_a must be > 0";
  if (!(c.max_wheel_radps > 0.0f)) return "max_wheel_radps must be > 0";
  if (!(c.watchdog_decel_radps2 > 0.0f)) return "watchdog_decel_radps2 must be > 0";
  return nullptr;
}

namespace {
std::array<VelocityPi, kNumWheels> make_pis(const FirmwareConfig& c) {
  const VelocityPiGains g{c.kp_a_per_radps, c.ki_a_per_rad, c.max_current_a};
  return {VelocityPi(g), VelocityPi(g), VelocityPi(g), VelocityPi(g)};
}
}  // namespace

McuCore::McuCore(const FirmwareConfig& config,
                 const std::array<MotorInterface*, kNumWheels>& motors)
    : config_(config), motors_(motors), pi_(make_pis(config)) {}

void McuCore::receive(std::span<const std::uint8_t> bytes, std::uint64_t now_us) {
  decoder_.feed(bytes, [&](const protocol::Message& m) { handle(m, now_us); });
}

void McuCore::handle(const protocol::Message& m, std::uint64_t now_us) {
  switch (m.type) {
    case protocol::MsgType::kWheelCmd:
      handle_wheel_cmd(m.wheel_cmd, now_us);
      break;
    case protocol::MsgType::kPing:
      send(protocol::Pong{m.ping.nonce, static_cast<std::uint32_t>(now_us)});
      break;
    default:
      // STATUS and PONG travel the other way: a frame this end cannot use.
      ++invalid_commands_;
      break;
  }
}

void McuCore::handle_wheel_cmd(const protocol::WheelCmd& cmd, std::uint64_t now_us) {
  for (const float w : cmd.w_radps) {
    if (!std::isfinite(w)) {
      // A NaN never reaches the wheels and the command is not valid (it neither feeds the
      // watchdog nor clears anything), but an e-stop is never lost to a bad number beside it:
      // the bit latches, and the next step() zeroes the setpoints as for a valid e-stop.
      ++invalid_commands_;
      if (cmd.estop()) estop_latched_ = true;
      return;
    }
  }
  has_command_ = true;
  last_command_us_ = now_us;
  timeout_us_ = 1000u * std::min(cmd.effective_timeout_ms(), kMaxCommandTimeoutMs);
  enable_ = cmd.enable();
  for (std::size_t i = 0; i < kNumWheels; ++i) {
    command_radps_[i] =
        std::clamp(cmd.w_radps[i], -config_.max_wheel_radps, config_.max_wheel_radps);
  }
  if (cmd.estop()) {
    estop_latched_ = true;
  } else if (cmd.enable() && !remote_stop_) {
    estop_latched_ = false;  // cleared only by enable + no e-stop, with the remote released
  }
  if (cmd.enable()) watchdog_tripped_ = false;
}

void McuCore::step(std::uint64_t now_us) {
  const std::uint64_t period_us = config_.control_period_us;
  std::uint64_t elapsed_us = stepped_ ? now_us - last_step_us_ : period_us;
  elapsed_us = std::min<std::uint64_t>(elapsed_us, 10 * period_us);  // after a stall
  const float dt_s = static_cast<float>(elapsed_us) * 1e-6f;
  stepped_ = true;
  last_step_us_ = now_us;

  // Inputs.
  if (remote_stop_) estop_latched_ = true;
  motor_fault_ = false;
  for (std::size_t i = 0; i < kNumWheels; ++i) {
    const WheelMapping& map = config_.wheels[i];
    const MotorInterface& motor = *motors_[map.motor_index];
    const float rotor_radps = motor.rotor_speed_radps();
    if (motor.fault() || !std::isfinite(rotor_radps)) {
      motor_fault_ = true;
      measured_radps_[i] = 0.0f;
    } else {
      measured_radps_[i] = static_cast<float>(map.sign) * rotor_radps / config_.gear_ratio;
    }
  }

  // Watchdog: no valid WHEEL_CMD for timeout_ms.
  if (!watchdog_tripped_ && has_command_ && now_us - last_command_us_ >= timeout_us_) {
    watchdog_tripped_ = true;
  }

  // Setpoints. Under the watchdog all four ramp down by one common factor (ramp.hpp): the
  // body keeps its direction of motion and turn ratio while it stops.
  if (estop_latched_ || motor_fault_ || !enable_) {
    setpoint_radps_.fill(0.0f);  // at once; the PI brakes and holds zero
  } else if (watchdog_tripped_) {
    ramp_toward_rest(setpoint_radps_, config_.watchdog_decel_radps2 * dt_s);
  } else {
    setpoint_radps_ = command_radps_;
  }

  // Velocity loops.
  for (std::size_t i = 0; i < kNumWheels; ++i) {
    const WheelMapping& map = config_.wheels[i];
    MotorInterface& motor = *motors_[map.motor_index];
    if (motor.fault()) {
      pi_[i].reset();
      motor.set_current_a(0.0f);
      continue;
    }
    const float current_a = pi_[i].update(setpoint_radps_[i], measured_radps_[i], dt_s);
    motor.set_current_a(static_cast<float>(map.sign) * current_a);
  }

  if (tick_ % config_.status_divider == 0) send_status(now_us);
  ++tick_;
}

std::uint16_t McuCore::status_flags() const {
  std::uint16_t f = 0;
  if (estop_latched_) f |= protocol::kStatusFlagEstop;
  if (watchdog_tripped_) f |= protocol::kStatusFlagWatchdog;
  if (motor_fault_) f |= protocol::kStatusFlagMotorFault;
  if (remote_stop_) f |= protocol::kStatusFlagRemoteStop;
  return f;
}

void McuCore::send_status(std::uint64_t now_us) {
  protocol::Status s;
  s.mcu_time_us = static_cast<std::uint32_t>(now_us);  // wraps every 71.6 min
  s.w_radps = measured_radps_;
  s.force_n = force_n_;
  s.flags = status_flags();
  s.rx_errors = static_cast<std::uint16_t>(rx_errors());  // wrapping counter on the wire
  send(s);
}

template <typename Msg>
void McuCore::send(const Msg& m) {
  std::array<std::uint8_t, protocol::kMaxWireFrameSize> frame{};
  const std::size_t n = protocol::encode_frame(m, tx_seq_, frame);
  if (n == 0 || n > kTxCapacity - tx_size_) {
    ++tx_overflows_;  // nobody drains the UART: drop the frame (the seq gap shows it)
  } else {
    for (std::size_t i = 0; i < n; ++i) tx_[(tx_head_ + tx_size_ + i) % kTxCapacity] = frame[i];
    tx_size_ += n;
  }
  ++tx_seq_;
}

std::size_t McuCore::transmit(std::span<std::uint8_t> out) {
  const std::size_t n = std::min(out.size(), tx_size_);
  for (std::size_t i = 0; i < n; ++i) out[i] = tx_[(tx_head_ + i) % kTxCapacity];
  tx_head_ = (tx_head_ + n) % kTxCapacity;
  tx_size_ -= n;
  return n;
}

}  // namespace canefollow::firmware
