#include "canefollow/backends/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace canefollow {
namespace {

struct BaudEntry {
  int baud;
  speed_t speed;
};
constexpr std::array<BaudEntry, 16> kBauds{{{9600, B9600},
                                            {19200, B19200},
                                            {38400, B38400},
                                            {57600, B57600},
                                            {115200, B115200},
                                            {230400, B230400},
                                            {460800, B460800},
                                            {500000, B500000},
                                            {576000, B576000},
                                            {921600, B921600},
                                            {1000000, B1000000},
                                            {1152000, B1152000},
                                            {1500000, B1500000},
                                            {2000000, B2000000},
                                            {3000000, B3000000},
                                            {4000000, B4000000}}};

speed_t speed_of(int baud) {
  for (const BaudEntry& e : kBauds) {
    if (e.baud == baud) return e.speed;
  }
  return B0;
}

}  // namespace

bool SerialPort::baud_supported(int baud) {
  return speed_of(baud) != B0;
}

std::string SerialPort::supported_bauds() {
  std::string s;
  for (const BaudEntry& e : kBauds) {
    if (!s.empty()) s += ", ";
    s += std::to_string(e.baud);
  }
  return s;
}

SerialPort::SerialPort(std::string path, int baud, double reconnect_interval_s)
    : path_(std::move(path)), baud_(baud), reconnect_interval_s_(reconnect_interval_s) {
  if (!baud_supported(baud)) {
    throw std::invalid_argument("base.serial.baud: " + std::to_string(baud) +
                                " is not supported; allowed: " + supported_bauds());
  }
  if (path_.empty()) throw std::invalid_argument("base.serial.port: empty; give a device path");
}

SerialPort::~SerialPort() {
  close();
}

void SerialPort::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool SerialPort::open() {
  close();
  const int fd = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    last_error_ = "cannot open " + path_ + ": " + std::strerror(errno);
    return false;
  }
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    last_error_ = "not a serial device " + path_ + ": " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  ::cfmakeraw(&tio);  // no echo, no line editing, no translation, 8 bits
  tio.c_cflag &= ~static_cast<tcflag_t>(PARENB | CSTOPB | CSIZE | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;  // 8N1, ignore modem lines
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  const speed_t speed = speed_of(baud_);
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0 ||
      ::tcsetattr(fd, TCSANOW, &tio) != 0) {
    last_error_ = "cannot configure " + path_ + ": " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  ::tcflush(fd, TCIOFLUSH);  // nothing stale from before we came
  fd_ = fd;
  if (ever_opened_) ++reconnects_;
  ever_opened_ = true;
  last_error_.clear();
  return true;
}

bool SerialPort::ensure_open(double t_s) {
  if (fd_ >= 0) return true;
  if (attempted_ && t_s - last_attempt_s_ < reconnect_interval_s_ && t_s >= last_attempt_s_) {
    return false;
  }
  attempted_ = true;
  last_attempt_s_ = t_s;
  return open();
}

void SerialPort::lose(const char* what, int err) {
  last_error_ = std::string("lost ") + path_ + " (" + what + ")";
  if (err != 0) last_error_ += std::string(": ") + std::strerror(err);
  close();
}

std::size_t SerialPort::read(std::span<std::uint8_t> out) {
  if (fd_ < 0 || out.empty()) return 0;
  const ssize_t n = ::read(fd_, out.data(), out.size());
  if (n > 0) return static_cast<std::size_t>(n);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return 0;
    lose("read", errno);
    return 0;
  }
  // n == 0: no data with VMIN = 0, or end of file after a hang-up; poll tells them apart.
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, 0) > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
    lose("hang-up", 0);
  }
  return 0;
}

std::size_t SerialPort::write(std::span<const std::uint8_t> bytes) {
  if (fd_ < 0) {
    bytes_dropped_ += bytes.size();
    return 0;
  }
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) lose("write", errno);
    break;
  }
  bytes_dropped_ += bytes.size() - done;
  return done;
}

}  // namespace canefollow
