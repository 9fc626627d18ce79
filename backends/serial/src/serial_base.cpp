#include "canefollow/backends/serial_base.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "canefollow/backends/status_from_wire.hpp"

namespace canefollow {

SerialBaseOptions SerialBaseOptions::from_config(const Config& config) {
  SerialBaseOptions o;
  o.port = config.base.serial.port;
  o.baud = config.base.serial.baud;
  o.link_timeout_s = config.safety.link_timeout_s;
  o.link_giveup_s = config.safety.link_giveup_s;
  return o;
}

namespace {
const SerialBaseOptions& checked(const SerialBaseOptions& o) {
  if (!(o.link_timeout_s > 0.0 && o.link_timeout_s <= 10.0)) {
    throw std::invalid_argument("safety.link_timeout_s: " + std::to_string(o.link_timeout_s) +
                                " is outside (0, 10] s");
  }
  if (!(o.link_giveup_s > 0.0 && o.link_giveup_s <= 60.0)) {
    throw std::invalid_argument("safety.link_giveup_s: " + std::to_string(o.link_giveup_s) +
                                " is outside (0, 60] s");
  }
  return o;
}
}  // namespace

SerialBase::SerialBase(const SerialBaseOptions& options)
    : options_(checked(options)), port_(options.port, options.baud, options.reconnect_interval_s) {
  port_.open();  // failure is not fatal: write()/read() keep trying
}

bool SerialBase::link_ok(double t_s) const {
  return port_.is_open() && status_.valid && t_s - status_.t_received_s <= options_.link_timeout_s;
}

void SerialBase::track_link(double t_s, bool ok) {
  if (!tracking_) {
    tracking_ = true;
    t_first_read_s_ = t_s;
  }
  if (ok) {
    lost_ = false;
    return;
  }
  if (!lost_) {
    lost_ = true;
    lost_had_status_ = status_.valid;
    t_last_status_s_ = status_.t_received_s;
    t_lost_s_ = status_.valid ? std::min(t_s, status_.t_received_s + options_.link_timeout_s)
                              : t_first_read_s_;
    lost_cause_ = port_.is_open() ? "STATUS silent" : port_.last_error();
  }
  if (!gave_up_ && t_s - t_lost_s_ >= options_.link_giveup_s) {
    gave_up_ = true;
    t_gave_up_s_ = t_s;
    gave_up_state_ = port_.is_open() ? "open, STATUS silent" : port_.last_error();
  }
}

std::string SerialBase::loss_report() const {
  if (!gave_up_) return {};
  char t[64];
  std::string s;
  if (lost_had_status_) {
    std::snprintf(t, sizeof t, "%.2f s (", t_lost_s_);
    s = "the serial link to the microcontroller on " + options_.port + " was lost at t = " + t +
        lost_cause_;
    std::snprintf(t, sizeof t, "; last STATUS at t = %.2f s)", t_last_status_s_);
    s += t;
  } else {
    std::snprintf(t, sizeof t, "%.2f s", t_first_read_s_);
    s = "no STATUS from the microcontroller on " + options_.port + " since the start at t = " + t;
  }
  std::snprintf(t, sizeof t, "%g s (at t = %.2f s: ", options_.link_giveup_s, t_gave_up_s_);
  return s + " and not back within safety.link_giveup_s = " + t + gave_up_state_ +
         "); the run was stopped, its last command disabling the wheels";
}

void SerialBase::after_reconnect() {
  if (port_.reconnects() != reconnects_seen_) {
    reconnects_seen_ = port_.reconnects();
    decoder_.reset();  // the MCU may have restarted its seq; drop any partial frame
  }
}

void SerialBase::write(double t_s, const WheelCommand& cmd) {
  port_.ensure_open(t_s);
  after_reconnect();
  protocol::WheelCmd wire;
  bool finite = true;
  for (std::size_t i = 0; i < 4; ++i) {
    finite = finite && std::isfinite(cmd.w_radps[i]);
    wire.w_radps[i] = static_cast<float>(cmd.w_radps[i]);
  }
  const bool motion_allowed = finite && link_ok(t_s);
  if (!motion_allowed) wire.w_radps = {};
  wire.flags = 0;
  if (cmd.enable && motion_allowed) wire.flags |= protocol::kCmdFlagEnable;
  if (cmd.estop) wire.flags |= protocol::kCmdFlagEstop;
  wire.timeout_ms = cmd.timeout_ms;
  std::array<std::uint8_t, protocol::kMaxWireFrameSize> frame{};
  const std::size_t n = protocol::encode_frame(wire, tx_seq_, frame);
  ++tx_seq_;
  if (port_.is_open() && port_.write(std::span(frame.data(), n)) == n) ++status_.commands_sent;
}

std::uint32_t SerialBase::ping(double t_s) {
  port_.ensure_open(t_s);
  after_reconnect();
  const std::uint32_t nonce = next_nonce_++;
  std::array<std::uint8_t, protocol::kMaxWireFrameSize> frame{};
  const std::size_t n = protocol::encode_frame(protocol::Ping{nonce}, tx_seq_, frame);
  ++tx_seq_;
  pending_nonce_ = nonce;
  ping_sent_s_ = t_s;
  port_.write(std::span(frame.data(), n));
  return nonce;
}

void SerialBase::on_message(const protocol::Message& m, double t_s) {
  if (m.type == protocol::MsgType::kStatus) {
    const protocol::Status& s = m.status;
    apply_status(s, t_s, status_);
    // The MCU's counter wraps at 16 bits; accumulate it. A big step back is a restart.
    if (!has_mcu_rx_errors_) {
      status_.rx_errors = s.rx_errors;
    } else {
      const auto delta = static_cast<std::uint16_t>(s.rx_errors - last_mcu_rx_errors_);
      status_.rx_errors += delta <= 0x8000u ? delta : s.rx_errors;
    }
    has_mcu_rx_errors_ = true;
    last_mcu_rx_errors_ = s.rx_errors;
  } else if (m.type == protocol::MsgType::kPong) {
    last_pong_mcu_us_ = m.pong.mcu_time_us;
    if (pending_nonce_ && *pending_nonce_ == m.pong.nonce) {
      last_rtt_s_ = t_s - ping_sent_s_;
      pending_nonce_.reset();
    }
  }
  // WHEEL_CMD and PING travel the other way: a healthy MCU never sends them; ignored.
}

BaseStatus SerialBase::read(double t_s) {
  port_.ensure_open(t_s);
  after_reconnect();
  std::array<std::uint8_t, 512> buf{};
  for (int i = 0; i < 64; ++i) {  // bounded: at most 32 KiB per call
    const std::size_t n = port_.read(buf);
    if (n == 0) break;
    decoder_.feed(std::span<const std::uint8_t>(buf.data(), n),
                  [&](const protocol::Message& m) { on_message(m, t_s); });
  }
  status_.host_rx_errors = decoder_.stats().dropped_total();
  status_.host_lost_frames = decoder_.stats().lost_frames;
  status_.link_ok = link_ok(t_s);
  track_link(t_s, status_.link_ok);
  return status_;
}

}  // namespace canefollow
