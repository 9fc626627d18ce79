#pragma once
// The real base: the microcontroller over a serial port (spec/protocol.md), behind the seam.
#include <cstdint>
#include <optional>
#include <string>

#include "canefollow/backends/base_backend.hpp"
#include "canefollow/backends/serial_port.hpp"
#include "canefollow/config/config.hpp"
#include "canefollow/protocol/protocol.hpp"

namespace canefollow {

struct SerialBaseOptions {
  std::string port = "/dev/ttyACM0";
  int baud = 921600;
  double link_timeout_s = 0.1;        // STATUS silence that counts as a lost link
  double reconnect_interval_s = 0.2;  // between attempts to open a lost device
  double link_giveup_s = 2.0;         // a lost link not back this long is given up (gave_up())
  /// Builds the options from Config::base.serial and Config::safety.link_timeout_s and
  /// link_giveup_s.
  static SerialBaseOptions from_config(const Config& config);
};

class SerialBase final : public BaseBackend {
 public:
  /// Throws std::invalid_argument on a bad baud, link timeout or give-up time (naming the
  /// key). Opens the port if it can (connected() tells; a program treats a port it cannot
  /// open at the start as bad input); if not, keeps trying from write()/read().
  explicit SerialBase(const SerialBaseOptions& options);
  explicit SerialBase(const Config& config) : SerialBase(SerialBaseOptions::from_config(config)) {}

  /// Sends one WHEEL_CMD. While the link is lost (no STATUS within link_timeout_s) or the
  /// command holds a non-finite speed, it sends enable clear and zero speeds instead (the MCU
  /// then brakes); the e-stop flag always goes through. Never throws.
  void write(double t_s, const WheelCommand& cmd) override;
  /// Drains the port and returns the newest status. Never throws.
  BaseStatus read(double t_s) override;

  /// Sends a PING; returns its nonce. The round trip appears in last_rtt_s() when read()
  /// sees the PONG.
  std::uint32_t ping(double t_s);
  std::optional<double> last_rtt_s() const { return last_rtt_s_; }
  std::optional<std::uint32_t> last_pong_mcu_time_us() const { return last_pong_mcu_us_; }

  bool connected() const { return port_.is_open(); }

  /// True once the link has been lost (link_ok false: no STATUS within link_timeout_s, or the
  /// device gone) for link_giveup_s without coming back, counted from the first read() when
  /// no STATUS ever came; stays true. The base keeps reconnecting, but a program ends its run:
  /// the loop stops and its last command disables the wheels.
  bool gave_up() const { return gave_up_; }
  /// One line for the operator: what was lost, when, and why, once gave_up(); empty before.
  std::string loss_report() const;
  const SerialPort& port() const { return port_; }
  const protocol::DecoderStats& rx_stats() const { return decoder_.stats(); }

 private:
  bool link_ok(double t_s) const;
  void track_link(double t_s, bool ok);
  void on_message(const protocol::Message& m, double t_s);
  void after_reconnect();

  SerialBaseOptions options_;
  SerialPort port_;
  protocol::StreamDecoder decoder_;
  BaseStatus status_;
  std::uint8_t tx_seq_ = 0;
  std::uint32_t reconnects_seen_ = 0;

  // Link loss (gave_up()): when the current loss began and the first read's time.
  bool tracking_ = false;
  double t_first_read_s_ = 0.0;
  bool lost_ = false;
  bool lost_had_status_ = false;  // a STATUS had come before the loss began
  double t_last_status_s_ = 0.0;  // ... at this time
  double t_lost_s_ = 0.0;
  std::string lost_cause_;
  bool gave_up_ = false;
  double t_gave_up_s_ = 0.0;
  std::string gave_up_state_;

  bool has_mcu_rx_errors_ = false;
  std::uint16_t last_mcu_rx_errors_ = 0;

  std::uint32_t next_nonce_ = 1;
  std::optional<std::uint32_t> pending_nonce_;
  double ping_sent_s_ = 0.0;
  std::optional<double> last_rtt_s_;
  std::optional<std::uint32_t> last_pong_mcu_us_;
};

}  // namespace canefollow
