#pragma once
// A Linux serial port (termios): raw 8N1, non-blocking, and reconnecting after the device
// disappears and comes back (USB unplug, a udev symlink re-pointed, a pty re-created).
// Nothing here throws after construction.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace canefollow {

class SerialPort {
 public:
  /// Throws std::invalid_argument naming base.serial.baud when `baud` is not one of
  /// supported_bauds(). Does not open the device yet.
  SerialPort(std::string path, int baud, double reconnect_interval_s = 0.2);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  /// Opens and configures the device; false (with last_error()) when it cannot.
  bool open();
  void close();
  bool is_open() const { return fd_ >= 0; }
  /// Opens the device again if it is closed and `reconnect_interval_s` has passed since the
  /// last attempt. Returns is_open().
  bool ensure_open(double t_s);

  /// Reads what is available (never blocks); 0 when nothing is. Closes the port when the
  /// device has gone (hang-up, I/O error).
  std::size_t read(std::span<std::uint8_t> out);
  /// Writes as much as the driver takes without blocking; returns the bytes written. Closes the
  /// port when the device has gone.
  std::size_t write(std::span<const std::uint8_t> bytes);

  const std::string& path() const { return path_; }
  int baud() const { return baud_; }
  /// The newest failure (open, configure, device lost), empty if none.
  const std::string& last_error() const { return last_error_; }
  /// Successful opens after the first one.
  std::uint32_t reconnects() const { return reconnects_; }
  /// Bytes the driver refused (output buffer full).
  std::uint64_t bytes_dropped() const { return bytes_dropped_; }
  int fd() const { return fd_; }

  static bool baud_supported(int baud);
  /// "9600, 19200, ..., 4000000": for error messages.
  static std::string supported_bauds();

 private:
  void lose(const char* what, int err);

  std::string path_;
  int baud_;
  double reconnect_interval_s_;
  int fd_ = -1;
  bool ever_opened_ = false;
  bool attempted_ = false;
  double last_attempt_s_ = 0.0;
  std::uint32_t reconnects_ = 0;
  std::uint64_t bytes_dropped_ = 0;
  std::string last_error_;
};

}  // namespace canefollow
