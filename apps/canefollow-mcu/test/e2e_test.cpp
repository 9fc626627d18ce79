// End to end: SerialBase (the computer's driver) against a canefollow-mcu child process (the
// firmware core on simulated motors) over a pseudo-terminal, in real time. The numbers these
// tests measure are printed ("[measured] ...") for the record.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "canefollow/backends/serial_base.hpp"
#include "canefollow/backends/serial_port.hpp"
#include "canefollow/protocol/protocol.hpp"
#include "mcu_process.hpp"

namespace canefollow {
namespace {

using Clock = std::chrono::steady_clock;

using test::McuProcess;

// The computer's side: a SerialBase on the steady clock.
class Host {
 public:
  explicit Host(const std::string& path) : base_(options(path)), start_(Clock::now()) {}
  static SerialBaseOptions options(const std::string& path) {
    SerialBaseOptions o;
    o.port = path;
    return o;
  }
  double now() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  // Runs the 120 Hz loop for `duration_s`: write `cmd` (unless `send` is false) then read;
  // `on_read` sees every read, polled each millisecond in between.
  void run(double duration_s, const WheelCommand& cmd, bool send = true,
           const std::function<bool(double, const BaseStatus&)>& on_read = {}) {
    const double end = now() + duration_s;
    double next_cmd = now();
    while (now() < end) {
      const double t = now();
      if (send && t >= next_cmd) {
        base_.write(t, cmd);
        last_write_s_ = t;
        next_cmd += 1.0 / 120.0;
      }
      status_ = base_.read(now());
      if (on_read && on_read(now(), status_)) return;
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
  // Reads until the link is up (first STATUS), at most 2 s.
  bool wait_link() {
    const double end = now() + 2.0;
    while (now() < end) {
      if (base_.read(now()).link_ok) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return false;
  }
  SerialBase base_;
  Clock::time_point start_;
  double last_write_s_ = 0.0;
  BaseStatus status_;
};

double max_abs(const std::array<double, 4>& w) {
  double m = 0.0;
  for (const double v : w) m = std::max(m, std::abs(v));
  return m;
}

WheelCommand command(std::array<double, 4> w, bool enable = true, bool estop = false,
                     std::uint16_t timeout_ms = 100) {
  WheelCommand c;
  c.w_radps = w;
  c.enable = enable;
  c.estop = estop;
  c.timeout_ms = timeout_ms;
  return c;
}

// canefollow-mcu run to completion with `args`; its exit status and standard error.
struct McuRun {
  int status = -1;
  std::string err;
};
McuRun run_mcu(const std::string& args) {
  const std::string err_path =
      ::testing::TempDir() + "mcu_options_" + std::to_string(::getpid()) + ".txt";
  const std::string cmd = std::string("'") + CANEFOLLOW_MCU_BIN + "' " + args + " >/dev/null 2>'" +
                          err_path + "' </dev/null";
  const int raw = std::system(cmd.c_str());
  McuRun r;
  r.status = (raw != -1 && WIFEXITED(raw)) ? WEXITSTATUS(raw) : -1;
  if (std::FILE* f = std::fopen(err_path.c_str(), "rb")) {
    std::array<char, 512> buf{};
    std::size_t n = 0;
    while ((n = std::fread(buf.data(), 1, buf.size(), f)) > 0) r.err.append(buf.data(), n);
    std::fclose(f);
  }
  std::remove(err_path.c_str());
  return r;
}

TEST(McuOptions, NonFiniteOrOutOfRangeNumbersAreRefusedInOneLine) {
  // Every numeric option: a NaN, an infinity or a value out of its range is exit 2 with one
  // line naming the option, the value and the allowed range (`--force nan` was accepted and
  // reported NaN in STATUS). Refused before any device or pty is opened.
  std::vector<std::pair<std::string, std::string>> cases{
      {"--force nan 0 0", "--force: nan: allowed -2000..2000 N for each of FX FY FZ"},
      {"--force 0 inf 0", "--force: inf: allowed -2000..2000 N for each of FX FY FZ"},
      {"--force 0 0 -2500", "--force: -2500: allowed -2000..2000 N for each of FX FY FZ"},
      {"--force 0 0 1e300", "--force: 1e300: allowed -2000..2000 N for each of FX FY FZ"},
      {"--force 0 0 2500", "--force: 2500: allowed -2000..2000 N for each of FX FY FZ"},
      {"--duration nan", "--duration: nan: allowed 0..1e6 s"},
      {"--duration inf", "--duration: inf: allowed 0..1e6 s"},
      {"--duration -5", "--duration: -5: allowed 0..1e6 s"},
      {"--remote-stop-at nan", "--remote-stop-at: nan: allowed 0..1e6 s"},
      {"--remote-release-at 1e7", "--remote-release-at: 1e7: allowed 0..1e6 s"},
      {"--fault-at inf", "--fault-at: inf: allowed 0..1e6 s"},
      {"--fault-clear-at -1", "--fault-clear-at: -1: allowed 0..1e6 s"},
      {"--corrupt-rate nan", "--corrupt-rate: nan: allowed 0..1"},
      {"--tau-ms inf", "--tau-ms: inf: allowed 1..1000 ms"},
      {"--tau-ms 0.5", "--tau-ms: 0.5: allowed 1..1000 ms"},
      {"--seed -1", "--seed: -1: allowed 0..4294967295"},
      {"--seed 4294967296", "--seed: 4294967296: allowed 0..4294967295"},
      {"--seed 1.5", "--seed: 1.5: allowed 0..4294967295"},
      {"--fault-motor nan", "--fault-motor: nan: allowed 0..3"},
      {"--fault-motor 4", "--fault-motor: 4: allowed 0..3"},
  };
  cases.emplace_back("--baud nan", "--baud: nan: allowed " + SerialPort::supported_bauds());
  cases.emplace_back("--baud 12345",
                     "--baud 12345: not supported; allowed: " + SerialPort::supported_bauds());
  for (const auto& [args, message] : cases) {
    // A short --duration: an option wrongly accepted ends the run (exit 0) instead of hanging.
    const bool has_duration = args.find("--duration") != std::string::npos;
    const McuRun r = run_mcu("--pty --quiet " + args + (has_duration ? "" : " --duration 0.02"));
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(r.err, "canefollow-mcu: " + message + "\n") << args;
  }
  // The edges of each range are allowed (a short run that ends by itself).
  const McuRun ok = run_mcu(
      "--pty --quiet --duration 0.02 --force -2000 0 2000 --corrupt-rate 1 --seed 4294967295 "
      "--tau-ms 1000 --fault-motor 3 --fault-at 0 --remote-stop-at 1e6");
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_EQ(ok.err, "");
}

TEST(McuEndToEnd, CommandedWheelSpeedsAreReached) {
  McuProcess mcu;
  ASSERT_TRUE(mcu.running());
  Host host(mcu.path());
  ASSERT_TRUE(host.wait_link());
  const std::array<double, 4> w{10.0, -5.0, 20.0, 30.0};
  host.run(0.8, command(w));
  ASSERT_TRUE(host.status_.link_ok);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(host.status_.w_meas_radps[i], w[i], 0.1) << i;
  EXPECT_FALSE(host.status_.watchdog_tripped);  // cleared by the first command with enable
  EXPECT_FALSE(host.status_.estop_active);
  EXPECT_EQ(host.status_.host_rx_errors, 0u);
  EXPECT_EQ(host.status_.rx_errors, 0u);
  EXPECT_GT(host.status_.commands_sent, 90u);  // 0.8 s at 120 Hz = 96
  EXPECT_EQ(mcu.stop(), 0);                    // SIGTERM: clean exit
}

// The achieved timing of a real-time measurement: the host loop's longest gap between reads
// (0.5 ms polls on an idle machine) and the longest gap between STATUS arrivals (4 ms from a
// timely canefollow-mcu), from the link's start to the end of the measurement.
struct TimingSeen {
  double last_read_s = -1.0, last_status_s = -1.0;
  double max_read_gap_ms = 0.0, max_status_gap_ms = 0.0;
  void observe(double t_s, const BaseStatus& s) {
    if (last_read_s >= 0.0) max_read_gap_ms = std::max(max_read_gap_ms, 1e3 * (t_s - last_read_s));
    last_read_s = t_s;
    if (s.valid && s.t_received_s != last_status_s) {
      if (last_status_s >= 0.0)
        max_status_gap_ms = std::max(max_status_gap_ms, 1e3 * (s.t_received_s - last_status_s));
      last_status_s = s.t_received_s;
    }
  }
};

void watchdog_trip(std::uint16_t timeout_ms) {
  McuProcess mcu;
  ASSERT_TRUE(mcu.running());
  Host host(mcu.path());
  ASSERT_TRUE(host.wait_link());
  TimingSeen seen;
  host.run(0.5, command({48.0, 48.0, -48.0, -48.0}, true, false, timeout_ms), true,
           [&](double t, const BaseStatus& s) {
             seen.observe(t, s);
             return false;
           });
  ASSERT_FALSE(host.status_.watchdog_tripped);
  ASSERT_NEAR(host.status_.w_meas_radps[0], 48.0, 0.2);
  // Commands stop; the STATUS stream goes on.
  const double last_cmd_s = host.last_write_s_;
  double trip_s = -1.0;
  host.run(1.0, {}, false, [&](double t, const BaseStatus& s) {
    seen.observe(t, s);
    if (s.watchdog_tripped) trip_s = t;
    return s.watchdog_tripped;
  });
  ASSERT_GT(trip_s, 0.0) << "watchdog never tripped";
  const double trip_ms = (trip_s - last_cmd_s) * 1e3;
  double rest_s = -1.0;
  host.run(1.0, {}, false, [&](double t, const BaseStatus& s) {
    if (max_abs(s.w_meas_radps) < 0.1) rest_s = t;
    return rest_s > 0.0;
  });
  ASSERT_GT(rest_s, 0.0) << "wheels never came to rest";
  const double rest_ms = (rest_s - trip_s) * 1e3;
  std::printf(
      "[measured] watchdog timeout %u ms: tripped %.1f ms after the last command, wheels "
      "at rest (< 0.1 rad/s) %.1f ms after the trip; host reads up to %.1f ms apart, STATUS "
      "up to %.1f ms apart\n",
      timeout_ms, trip_ms, rest_ms, seen.max_read_gap_ms, seen.max_status_gap_ms);
  // How late this run was: the host's reads beyond their 0.5 ms poll, canefollow-mcu's STATUS
  // beyond its 4 ms period. A machine too busy to keep real time cannot measure a 40 ms
  // timeout (two busy processes beside this test on 2 cores: 94 ms read for 40): beyond 10 ms
  // of lateness the test says so and skips.
  const double slack_ms = std::max({0.0, seen.max_read_gap_ms - 0.5, seen.max_status_gap_ms - 4.0});
  constexpr double kMaxSlackMs = 10.0;
  if (slack_ms > kMaxSlackMs) {
    GTEST_SKIP() << "[not measured] the machine could not keep real time: host reads up to "
                 << seen.max_read_gap_ms << " ms apart, STATUS up to " << seen.max_status_gap_ms
                 << " ms apart (" << slack_ms << " ms late, allowed " << kMaxSlackMs
                 << "); the trip read " << trip_ms << " ms for " << timeout_ms;
  }
  // Trips at timeout_ms, seen by the host at the next STATUS (one every 4 ms at 250 Hz) after
  // the 2 ms tick that trips, plus the pty and the host's 0.5 ms poll: within 4 + 2 + 1 ms
  // after it, plus the lateness measured (on an idle machine 0.7-3.0 ms after, 0-3 ms of
  // lateness). Early by at most one tick (2 ms: a command is stamped within the tick it
  // arrives in) and by canefollow-mcu's lateness (a command read on a catch-up tick gets its
  // earlier simulated time: 98.3 ms for 100 was seen under load).
  EXPECT_GE(trip_ms, timeout_ms - 2.0 - slack_ms);
  EXPECT_LE(trip_ms, timeout_ms + 7.0 + slack_ms);
  EXPECT_LE(rest_ms, 200.0);  // from full speed within 200 ms (protocol.md)
  EXPECT_TRUE(host.base_.read(host.now()).watchdog_tripped);  // stays until enable
}

TEST(McuEndToEnd, WatchdogTripsAtDefault100MsAndWheelsComeToRest) {
  watchdog_trip(100);
}
TEST(McuEndToEnd, WatchdogFollowsTheCommandsTimeoutMs) {
  watchdog_trip(40);
}

TEST(McuEndToEnd, EstopZeroesTheWheelsAtOnceAndClearsWithEnable) {
  McuProcess mcu;
  ASSERT_TRUE(mcu.running());
  Host host(mcu.path());
  ASSERT_TRUE(host.wait_link());
  const std::array<double, 4> w{30.0, 30.0, 30.0, 30.0};
  host.run(0.5, command(w));
  ASSERT_NEAR(host.status_.w_meas_radps[2], 30.0, 0.1);
  const double estop_s = host.now();
  double zero_s = -1.0;
  host.run(1.0, command(w, true, true), true, [&](double t, const BaseStatus& s) {
    if (s.estop_active && max_abs(s.w_meas_radps) < 0.5) zero_s = t;
    return zero_s > 0.0;
  });
  ASSERT_GT(zero_s, 0.0);
  const double reaction_ms = (zero_s - estop_s) * 1e3;
  std::printf("[measured] e-stop command to all wheels < 0.5 rad/s from 30 rad/s: %.1f ms\n",
              reaction_ms);
  EXPECT_LT(reaction_ms, 60.0);  // ~20 ms on the plant (firmware_test), plus STATUS and pty
  host.run(0.5, command(w));     // enable, e-stop clear
  EXPECT_FALSE(host.status_.estop_active);
  EXPECT_NEAR(host.status_.w_meas_radps[2], 30.0, 0.1);
}

TEST(McuEndToEnd, RemoteStopHoldsUntilReleasedAndCommanded) {
  McuProcess mcu;
  ASSERT_TRUE(mcu.running());
  Host host(mcu.path());
  ASSERT_TRUE(host.wait_link());
  const std::array<double, 4> w{15.0, 15.0, 15.0, 15.0};
  host.run(0.4, command(w));
  mcu.signal(SIGUSR1);  // the operator presses the remote
  host.run(0.3, command(w));
  EXPECT_TRUE(host.status_.remote_stop);
  EXPECT_TRUE(host.status_.estop_active);
  EXPECT_LT(max_abs(host.status_.w_meas_radps), 0.1);
  mcu.signal(SIGUSR1);  // released; commands with enable clear it
  host.run(0.4, command(w));
  EXPECT_FALSE(host.status_.remote_stop);
  EXPECT_FALSE(host.status_.estop_active);
  EXPECT_NEAR(host.status_.w_meas_radps[1], 15.0, 0.1);
}

TEST(McuEndToEnd, CorruptedFramesAreCountedAndSurvived) {
  // Both directions: the MCU flips one bit in 1 of 400 bytes it sends (about one STATUS in
  // ten), and a second writer on the port injects corrupted WHEEL_CMDs and garbage.
  McuProcess mcu({"--corrupt-rate", "0.0025", "--seed", "7"});
  ASSERT_TRUE(mcu.running());
  Host host(mcu.path());
  ASSERT_TRUE(host.wait_link());
  SerialPort injector(mcu.path(), 921600);
  ASSERT_TRUE(injector.open());
  const std::array<double, 4> w{12.0, 12.0, -12.0, -12.0};
  int injected = 0;
  int link_lost_reads = 0;
  host.run(0.3, command(w));
  const std::uint32_t host_errors_before = host.status_.host_rx_errors;
  const std::uint32_t lost_before = host.status_.host_lost_frames;
  const auto mcu_time_before = host.status_.mcu_time_us;
  double next_inject = host.now();
  const double inject_until = host.now() + 1.8;  // the last STATUS then counts them all
  host.run(2.0, command(w), true, [&](double t, const BaseStatus& s) {
    if (!s.link_ok) ++link_lost_reads;
    if (t >= next_inject && t < inject_until) {
      next_inject += 0.02;
      protocol::WheelCmd bad;
      bad.w_radps = {-40.0f, -40.0f, 40.0f, 40.0f};  // must never act
      bad.flags = protocol::kCmdFlagEnable;
      std::array<std::uint8_t, protocol::kMaxWireFrameSize> f{};
      const std::size_t n = protocol::encode_frame(bad, 0, f);
      f[4] ^= 0x08;  // a speed byte: bad CRC
      injector.write(std::span(f.data(), n));
      const std::uint8_t junk[] = {0x55, 0x00};  // a block that decodes to nothing useful
      injector.write(junk);
      injected += 2;
    }
    return false;
  });
  const BaseStatus s = host.status_;
  const double span_s = static_cast<double>(s.mcu_time_us - mcu_time_before) * 1e-6;
  const std::uint32_t host_errors = s.host_rx_errors - host_errors_before;
  const std::uint32_t lost = s.host_lost_frames - lost_before;
  const double status_sent = span_s * 250.0;
  std::printf(
      "[measured] corruption: MCU counted %u of %d injected bad frames; host dropped %u "
      "and missed %u of ~%.0f STATUS frames (%.1f %%) at 0.25 %% corrupted bytes; link "
      "lost on %d reads\n",
      s.rx_errors, injected, host_errors, lost, status_sent, 100.0 * lost / status_sent,
      link_lost_reads);
  EXPECT_EQ(s.rx_errors, static_cast<std::uint32_t>(injected));  // every one counted
  EXPECT_GT(host_errors, 0u);
  EXPECT_GE(lost, host_errors / 2);  // each dropped frame leaves a seq hole (or two halves)
  EXPECT_LT(lost, status_sent * 0.3);
  EXPECT_TRUE(s.link_ok);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(s.w_meas_radps[i], w[i], 0.1) << i;
}

TEST(McuEndToEnd, PingIsAnsweredAndRoundTripMeasured) {
  McuProcess mcu;
  ASSERT_TRUE(mcu.running());
  Host host(mcu.path());
  ASSERT_TRUE(host.wait_link());
  std::vector<double> rtt_ms;
  for (int i = 0; i < 30; ++i) {
    host.base_.ping(host.now());
    const double end = host.now() + 0.5;
    std::optional<double> before = host.base_.last_rtt_s();
    while (host.now() < end) {
      host.base_.read(host.now());
      if (host.base_.last_rtt_s() != before) break;
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    ASSERT_TRUE(host.base_.last_rtt_s().has_value()) << "no PONG for ping " << i;
    rtt_ms.push_back(*host.base_.last_rtt_s() * 1e3);
  }
  std::sort(rtt_ms.begin(), rtt_ms.end());
  std::printf("[measured] PING round trip over the pty: median %.3f ms, max %.3f ms (30 pings)\n",
              rtt_ms[rtt_ms.size() / 2], rtt_ms.back());
  EXPECT_LT(rtt_ms[rtt_ms.size() / 2], 5.0);
}

}  // namespace
}  // namespace canefollow
