// canefollow-mcu: the microcontroller's firmware core built for the host, against four
// simulated M3508 motors, speaking spec/protocol.md on a serial device or a pseudo-terminal.
// Paced by the steady clock at 500 Hz. Point the computer side at it, e.g.
//   canefollow-mcu --pty            # prints /dev/pts/N on stdout
//   canefollow sim --base serial:/dev/pts/N
//
// Exit: 0 done (duration reached or SIGTERM), 130 after SIGINT, 2 bad option, 1 the device
// could not be opened.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "canefollow/backends/serial_port.hpp"
#include "canefollow/firmware/host/simulated_board.hpp"

namespace {

volatile sig_atomic_t g_stop_signal = 0;
volatile sig_atomic_t g_toggle_remote = 0;
volatile sig_atomic_t g_toggle_fault = 0;

void on_stop(int sig) {
  g_stop_signal = sig;
}
void on_usr1(int) {
  g_toggle_remote = 1;
}
void on_usr2(int) {
  g_toggle_fault = 1;
}

void install_signals() {
  struct sigaction sa {};
  sigemptyset(&sa.sa_mask);
  sa.sa_handler = on_stop;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sa.sa_handler = on_usr1;
  sigaction(SIGUSR1, &sa, nullptr);
  sa.sa_handler = on_usr2;
  sigaction(SIGUSR2, &sa, nullptr);
  sa.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &sa, nullptr);
}

// The byte link: a serial device (reconnecting) or the master of a pty we created.
class Link {
 public:
  virtual ~Link() = default;
  virtual int fd() const = 0;  // -1 while not connected
  virtual std::size_t read(std::span<std::uint8_t> out) = 0;
  virtual void write(std::span<const std::uint8_t> bytes) = 0;
  virtual void maintain(double /*t_s*/) {}
};

class DeviceLink final : public Link {
 public:
  DeviceLink(const std::string& path, int baud) : port_(path, baud) {}
  bool open() { return port_.open(); }
  const std::string& error() const { return port_.last_error(); }
  int fd() const override { return port_.fd(); }
  std::size_t read(std::span<std::uint8_t> out) override { return port_.read(out); }
  void write(std::span<const std::uint8_t> bytes) override { port_.write(bytes); }
  void maintain(double t_s) override {
    const bool was_open = port_.is_open();
    if (!port_.ensure_open(t_s) && was_open) {
      std::fprintf(stderr, "canefollow-mcu: %s, retrying\n", port_.last_error().c_str());
    }
  }

 private:
  canefollow::SerialPort port_;
};

class PtyLink final : public Link {
 public:
  bool open(std::string& error) {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) {
      error = std::string("cannot create a pty: ") + std::strerror(errno);
      return false;
    }
    slave_path_ = ::ptsname(master_);
    ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
    // Hold the slave open ourselves: the master then never sees a hang-up when the computer
    // side closes and reopens it. Raw at once, so nothing is echoed or translated.
    slave_ = ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
    termios tio{};
    if (slave_ < 0 || ::tcgetattr(slave_, &tio) != 0) {
      error = "cannot open " + slave_path_ + ": " + std::strerror(errno);
      return false;
    }
    ::cfmakeraw(&tio);
    ::tcsetattr(slave_, TCSANOW, &tio);
    return true;
  }
  ~PtyLink() override {
    if (slave_ >= 0) ::close(slave_);
    if (master_ >= 0) ::close(master_);
  }
  const std::string& slave_path() const { return slave_path_; }
  int fd() const override { return master_; }
  std::size_t read(std::span<std::uint8_t> out) override {
    const ssize_t n = ::read(master_, out.data(), out.size());
    return n > 0 ? static_cast<std::size_t>(n) : 0;
  }
  void write(std::span<const std::uint8_t> bytes) override {
    // Nobody reading: the pty buffer fills and the rest is dropped, like a UART with no
    // listener.
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(master_, bytes.data() + done, bytes.size() - done);
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
  }

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
};

struct Options {
  std::string port;
  bool pty = false;
  int baud = 921600;
  double duration_s = 0.0;
  std::optional<double> remote_stop_at_s;
  std::optional<double> remote_release_at_s;
  int fault_motor = 0;
  std::optional<double> fault_at_s;
  std::optional<double> fault_clear_at_s;
  std::vector<double> force_n{0.0, 0.0, 0.0};  // N; double: 1e300 reads, then is refused
  double corrupt_rate = 0.0;  // probability per transmitted byte of one flipped bit
  std::uint32_t seed = 1;
  double tau_ms = 40.0;
  bool quiet = false;
};

int bad_option(const std::string& line) {
  std::fprintf(stderr, "canefollow-mcu: %s\n", line.c_str());
  return 2;
}

// Checks a numeric option's text before CLI11 converts it: the whole text a number (a decimal
// integer if `integer`), finite (no nan, no inf) and in [lo, hi]. A failure reaches
// bad_option() as one line, "--NAME: TEXT: allowed ALLOWED"; `allowed` also shows in --help.
CLI::Validator number_in(double lo, double hi, const std::string& allowed, bool integer = false) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const char* begin = text.c_str();
        const char* end = begin + text.size();
        char* parsed_end = nullptr;
        const double v = std::strtod(begin, &parsed_end);
        bool ok = parsed_end == end && end != begin && std::isfinite(v) && v >= lo && v <= hi;
        if (ok && integer) {
          long long i = 0;
          const auto [p, ec] = std::from_chars(begin, end, i);
          ok = ec == std::errc{} && p == end;
        }
        return ok ? std::string() : text + ": allowed " + allowed;
      },
      allowed);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "canefollow-mcu: the firmware core against simulated motors, speaking the serial protocol "
      "(spec/protocol.md). SIGUSR1 toggles the remote e-stop, SIGUSR2 a fault of --fault-motor."};
  const std::string times = "0..1e6 s";
  app.add_option("--port", o.port, "serial device path to speak on (e.g. one side of a pty)");
  app.add_flag("--pty", o.pty, "create a pty pair and print the computer's side on stdout");
  app.add_option("--baud", o.baud, "baud rate of --port")
      ->capture_default_str()
      ->check(number_in(1, 1 << 30, canefollow::SerialPort::supported_bauds(), true));
  app.add_option("--duration", o.duration_s, "stop after S seconds (0: run until a signal)")
      ->check(number_in(0.0, 1e6, times));
  app.add_option("--remote-stop-at", o.remote_stop_at_s, "press the remote e-stop at S s")
      ->check(number_in(0.0, 1e6, times));
  app.add_option("--remote-release-at", o.remote_release_at_s, "release it at S s")
      ->check(number_in(0.0, 1e6, times));
  app.add_option("--fault-motor", o.fault_motor, "motor index for fault injection")
      ->check(number_in(0, 3, "0..3", true));
  app.add_option("--fault-at", o.fault_at_s, "the motor reports a fault from S s")
      ->check(number_in(0.0, 1e6, times));
  app.add_option("--fault-clear-at", o.fault_clear_at_s, "and stops at S s")
      ->check(number_in(0.0, 1e6, times));
  // 2000 N per axis: about 200 kg on the handle, beyond any load a user puts on it.
  app.add_option("--force", o.force_n, "handle force FX FY FZ in N")
      ->expected(3)
      ->check(number_in(-2000.0, 2000.0, "-2000..2000 N for each of FX FY FZ"));
  app.add_option("--corrupt-rate", o.corrupt_rate,
                 "probability per sent byte of a flipped bit (link fault injection)")
      ->check(number_in(0.0, 1.0, "0..1"));
  app.add_option("--seed", o.seed, "seed of the corruption")
      ->check(number_in(0.0, 4294967295.0, "0..4294967295", true));
  app.add_option("--tau-ms", o.tau_ms, "time constant of the simulated wheels, ms")
      ->capture_default_str()
      ->check(number_in(1.0, 1000.0, "1..1000 ms"));
  app.add_flag("--quiet", o.quiet, "no summary on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return bad_option(e.what());
  }

  if (o.pty == !o.port.empty()) {
    return bad_option("give exactly one of --port PATH and --pty");
  }
  if (!canefollow::SerialPort::baud_supported(o.baud)) {
    return bad_option("--baud " + std::to_string(o.baud) +
                      ": not supported; allowed: " + canefollow::SerialPort::supported_bauds());
  }

  std::unique_ptr<Link> link;
  if (o.pty) {
    auto pty = std::make_unique<PtyLink>();
    std::string error;
    if (!pty->open(error)) {
      std::fprintf(stderr, "canefollow-mcu: %s\n", error.c_str());
      return 1;
    }
    std::printf("%s\n", pty->slave_path().c_str());
    std::fflush(stdout);
    link = std::move(pty);
  } else {
    auto dev = std::make_unique<DeviceLink>(o.port, o.baud);
    if (!dev->open()) {
      std::fprintf(stderr, "canefollow-mcu: %s\n", dev->error().c_str());
      return 1;
    }
    link = std::move(dev);
  }
  install_signals();

  canefollow::firmware::FirmwareConfig firmware;
  canefollow::firmware::host::MotorPlantConfig plant;
  plant.tau_s = o.tau_ms * 1e-3;
  canefollow::firmware::host::SimulatedBoard board(firmware, plant);
  board.core().set_handle_force_n({static_cast<float>(o.force_n[0]),
                                   static_cast<float>(o.force_n[1]),
                                   static_cast<float>(o.force_n[2])});
  const auto fault_motor = static_cast<std::size_t>(o.fault_motor);

  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::uint64_t bytes_corrupted = 0;

  // Simulated time advances in exact 2 ms ticks (the plant and the PI see a fixed step, as on
  // the board's timer interrupt); the steady clock paces it, with catch-up after a late wake.
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const std::uint64_t period_us = firmware.control_period_us;
  std::uint64_t sim_us = 0;
  bool remote = false;
  bool fault = false;
  std::array<std::uint8_t, 1024> rx{};
  std::array<std::uint8_t, 1024> tx{};
  const auto wall_us = [&] {
    return static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - start).count());
  };
  const auto flush_tx = [&] {
    std::size_t n = 0;
    while ((n = board.transmit(tx)) > 0) {
      if (o.corrupt_rate > 0.0) {
        for (std::size_t i = 0; i < n; ++i) {
          if (uniform(rng) < o.corrupt_rate) {
            tx[i] = static_cast<std::uint8_t>(tx[i] ^ (1u << (rng() % 8)));
            ++bytes_corrupted;
          }
        }
      }
      link->write(std::span<const std::uint8_t>(tx.data(), n));
    }
  };
  const auto tick = [&] {
    sim_us += period_us;
    const double t_s = static_cast<double>(sim_us) * 1e-6;
    // Scheduled and signalled events.
    bool want_remote = remote;
    if (o.remote_stop_at_s && t_s >= *o.remote_stop_at_s) want_remote = true;
    if (o.remote_release_at_s && t_s >= *o.remote_release_at_s &&
        (!o.remote_stop_at_s || *o.remote_release_at_s > *o.remote_stop_at_s)) {
      want_remote = false;
    }
    if (g_toggle_remote != 0) {
      g_toggle_remote = 0;
      want_remote = !remote;
      o.remote_stop_at_s.reset();  // a signal takes over from the schedule
      o.remote_release_at_s.reset();
    }
    remote = want_remote;
    board.core().set_remote_stop(remote);
    bool want_fault = fault;
    if (o.fault_at_s && t_s >= *o.fault_at_s) want_fault = true;
    if (o.fault_clear_at_s && t_s >= *o.fault_clear_at_s) want_fault = false;
    if (g_toggle_fault != 0) {
      g_toggle_fault = 0;
      want_fault = !fault;
      o.fault_at_s.reset();
      o.fault_clear_at_s.reset();
    }
    fault = want_fault;
    board.motor(fault_motor).set_fault(fault);
    link->maintain(t_s);
    board.step(sim_us);
    flush_tx();
  };

  // Scheduling stalls of this process (a real board's timer interrupt has none): how late the
  // loop woke for a due tick, worst case and how often by more than 10 ms. A stall longer
  // than the host's link timeout (safety.link_timeout_s, 100 ms) silences STATUS that long.
  std::uint64_t max_late_us = 0;
  unsigned long late_10ms = 0;
  board.step(0);
  while (g_stop_signal == 0) {
    if (o.duration_s > 0.0 && static_cast<double>(sim_us) * 1e-6 >= o.duration_s) break;
    // Ticks that are due; after a long stall (> 50 ms) skip ahead rather than race.
    std::uint64_t now = wall_us();
    if (now > sim_us + period_us) {
      const std::uint64_t late_us = now - (sim_us + period_us);
      max_late_us = std::max(max_late_us, late_us);
      if (late_us > 10000u) ++late_10ms;
    }
    if (now > sim_us + 25 * period_us) sim_us = now - period_us;
    while (sim_us + period_us <= now) tick();
    // Until the next tick: take bytes as they come (commands and PINGs act at once), stamped
    // with the MCU's clock.
    while (g_stop_signal == 0) {
      now = wall_us();
      const std::uint64_t next_us = sim_us + period_us;
      if (now >= next_us) break;
      const std::uint64_t left_ns = (next_us - now) * 1000u;
      timespec ts{static_cast<time_t>(left_ns / 1000000000u),
                  static_cast<long>(left_ns % 1000000000u)};
      if (link->fd() < 0) {
        ::nanosleep(&ts, nullptr);
        break;
      }
      pollfd p{link->fd(), POLLIN, 0};
      if (::ppoll(&p, 1, &ts, nullptr) <= 0) continue;
      if ((p.revents & POLLIN) == 0) {
        ::nanosleep(&ts, nullptr);  // hang-up or error: the tick's maintain() handles it
        break;
      }
      const std::size_t n = link->read(rx);
      if (n == 0) continue;
      const std::uint64_t stamp_us = std::clamp(wall_us(), sim_us, sim_us + period_us - 1);
      board.receive(std::span<const std::uint8_t>(rx.data(), n), stamp_us);
      flush_tx();  // a PONG goes out at once
    }
  }

  if (!o.quiet) {
    const auto& st = board.core().rx_stats();
    std::fprintf(stderr,
                 "canefollow-mcu: %.1f s, %u frames in, %u rx errors (crc %u, cobs %u, length "
                 "%u, type %u, oversize %u, short %u), %u lost, %llu bytes corrupted out; "
                 "woke late by up to %.1f ms (%lu times by more than 10 ms)\n",
                 static_cast<double>(sim_us) * 1e-6, st.frames_ok, board.core().rx_errors(),
                 st.dropped_bad_crc, st.dropped_cobs, st.dropped_wrong_length,
                 st.dropped_unknown_type, st.dropped_oversize, st.dropped_too_short, st.lost_frames,
                 static_cast<unsigned long long>(bytes_corrupted),
                 static_cast<double>(max_late_us) * 1e-3, late_10ms);
  }
  return g_stop_signal == SIGINT ? 130 : 0;
}
