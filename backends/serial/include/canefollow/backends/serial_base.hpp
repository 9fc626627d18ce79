#pragma once
// The real base: the microcontroller over a serial port (spec/protocol.md), behind the seam.
#include <cstdint>
#include <optional>
#include <string>

#include "canefollow/backends/seam.hpp"
#include "canefollow/backends/serial_port.hpp"
#include "canefollow/config/config.hpp"
#include "canefollow/protocol/protocol.hpp"

namespace canefollow {

struct SerialBaseOptions {
  std::string port = "/dev/ttyACM0";
  int baud = 921600;
  double link_timeout_s = 0.1;        // STATUS silence that counts as a lost link
  double reconnect_interval_s = 0.2;  // between attempts to open a lost device
  /// Builds the options from Config::base.serial and Config::safety.link_timeout_s.
  static SerialBaseOptions from_config(const Config& config);
};

class SerialBase final : public BaseBackend {
 public:
  /// Throws std::invalid_argument on a bad baud or link timeout (naming the key). Opens the
  /// port if it can; if not, keeps trying from write()/read().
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
  const SerialPort& port() const { return port_; }
  const protocol::DecoderStats& rx_stats() const { return decoder_.stats(); }

 private:
  bool link_ok(double t_s) const;
  void on_message(const protocol::Message& m, double t_s);
  void after_reconnect();

  SerialBaseOptions options_;
  SerialPort port_;
  protocol::StreamDecoder decoder_;
  BaseStatus status_;
  std::uint8_t tx_seq_ = 0;
  std::uint32_t reconnects_seen_ = 0;

  bool has_mcu_rx_errors_ = false;
  std::uint16_t last_mcu_rx_errors_ = 0;

  std::uint32_t next_nonce_ = 1;
  std::optional<std::uint32_t> pending_nonce_;
  double ping_sent_s_ = 0.0;
  std::optional<double> last_rtt_s_;
  std::optional<std::uint32_t> last_pong_mcu_us_;
};

}  // namespace canefollow
