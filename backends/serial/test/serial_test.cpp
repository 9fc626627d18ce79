#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "canefollow/backends/serial_base.hpp"
#include "canefollow/backends/serial_port.hpp"
#include "canefollow/protocol/protocol.hpp"

namespace canefollow {
namespace {

namespace proto = canefollow::protocol;
using Bytes = std::vector<std::uint8_t>;

// The microcontroller's side of a pseudo-terminal: the master. The port under test opens the
// slave by its path (through a symlink, like a udev name, so it can be re-pointed).
class PtyMaster {
 public:
  PtyMaster() {
    fd_ = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (fd_ < 0 || ::grantpt(fd_) != 0 || ::unlockpt(fd_) != 0) throw std::runtime_error("pty");
    slave_path_ = ::ptsname(fd_);
    ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) | O_NONBLOCK);
  }
  ~PtyMaster() { close(); }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  const std::string& slave_path() const { return slave_path_; }
  void write(const Bytes& b) {
    ASSERT_EQ(::write(fd_, b.data(), b.size()), static_cast<ssize_t>(b.size()));
  }
  // Reads what arrives within `timeout_ms`.
  Bytes read_for(int timeout_ms) {
    Bytes out;
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < end) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 5) > 0 && (p.revents & POLLIN)) {
        std::uint8_t buf[256];
        const ssize_t n = ::read(fd_, buf, sizeof(buf));
        if (n > 0) out.insert(out.end(), buf, buf + n);
      }
    }
    return out;
  }

 private:
  int fd_ = -1;
  std::string slave_path_;
};

class LinkDir {
 public:
  LinkDir() {
    char tmpl[] = "/tmp/cf_serial_test_XXXXXX";
    dir_ = ::mkdtemp(tmpl);
    link_ = dir_ + "/ttyMCU";
  }
  ~LinkDir() { std::filesystem::remove_all(dir_); }
  void point_to(const std::string& target) {
    std::filesystem::remove(link_);
    std::filesystem::create_symlink(target, link_);
  }
  void remove() { std::filesystem::remove(link_); }
  const std::string& path() const { return link_; }

 private:
  std::string dir_;
  std::string link_;
};

template <typename Msg>
Bytes frame(const Msg& m, std::uint8_t seq) {
  std::array<std::uint8_t, proto::kMaxWireFrameSize> buf{};
  const std::size_t n = proto::encode_frame(m, seq, buf);
  return {buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n)};
}

std::vector<proto::Message> decode(const Bytes& b) {
  proto::StreamDecoder d;
  std::vector<proto::Message> out;
  d.feed(b, [&](const proto::Message& m) { out.push_back(m); });
  return out;
}

SerialBaseOptions options_for(const std::string& path) {
  SerialBaseOptions o;
  o.port = path;
  o.baud = 921600;
  return o;
}

TEST(SerialPort, UnsupportedBaudIsRejectedNamingTheKey) {
  try {
    SerialPort p("/dev/null", 12345);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("base.serial.baud: 12345"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("921600"), std::string::npos);
  }
}

TEST(SerialPort, MissingDeviceFailsWithoutThrowing) {
  SerialPort p("/nonexistent/ttyX", 921600);
  EXPECT_FALSE(p.open());
  EXPECT_NE(p.last_error().find("/nonexistent/ttyX"), std::string::npos);
  std::uint8_t buf[8];
  EXPECT_EQ(p.read(buf), 0u);
}

TEST(SerialPort, BytesCrossBothWaysUnchanged) {
  PtyMaster mcu;
  SerialPort port(mcu.slave_path(), 921600);
  ASSERT_TRUE(port.open()) << port.last_error();
  // Every byte value, including the ones a cooked tty would translate (CR, LF, ^C, ^S, 0x00).
  Bytes all(256);
  for (int i = 0; i < 256; ++i) all[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i);
  ASSERT_EQ(port.write(all), 256u);
  EXPECT_EQ(mcu.read_for(100), all);
  mcu.write(all);
  Bytes got;
  for (int i = 0; i < 50 && got.size() < 256; ++i) {
    std::uint8_t buf[512];
    const std::size_t n = port.read(buf);
    got.insert(got.end(), buf, buf + n);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_EQ(got, all);
  EXPECT_TRUE(port.is_open());
}

TEST(SerialPort, ClosesWhenTheDeviceGoesAndReopensWhenItComesBack) {
  LinkDir dir;
  auto mcu = std::make_unique<PtyMaster>();
  dir.point_to(mcu->slave_path());
  SerialPort port(dir.path(), 921600, 0.2);
  ASSERT_TRUE(port.ensure_open(0.0));
  mcu.reset();  // the device disappears
  dir.remove();
  std::uint8_t buf[16];
  EXPECT_EQ(port.read(buf), 0u);
  EXPECT_FALSE(port.is_open());
  EXPECT_NE(port.last_error().find("lost"), std::string::npos);
  EXPECT_FALSE(port.ensure_open(0.5));  // still gone
  mcu = std::make_unique<PtyMaster>();  // it comes back, under the same name
  dir.point_to(mcu->slave_path());
  EXPECT_FALSE(port.ensure_open(0.6));  // 0.1 s after the last attempt: not yet
  EXPECT_TRUE(port.ensure_open(0.75));
  EXPECT_EQ(port.reconnects(), 1u);
  port.write(Bytes{1, 2, 3});
  EXPECT_EQ(mcu->read_for(50), (Bytes{1, 2, 3}));
}

TEST(SerialBase, WriteSendsWheelCmdWithCountingSeq) {
  PtyMaster mcu;
  SerialBase base(options_for(mcu.slave_path()));
  ASSERT_TRUE(base.connected());
  // Link up first: one STATUS.
  mcu.write(frame(proto::Status{}, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(base.read(1.0).link_ok);
  WheelCommand cmd;
  cmd.w_radps = {1.0, -2.5, 0.0, 4.0};
  cmd.enable = true;
  cmd.timeout_ms = 100;
  base.write(1.001, cmd);
  base.write(1.002, cmd);
  const auto msgs = decode(mcu.read_for(50));
  ASSERT_EQ(msgs.size(), 2u);
  EXPECT_EQ(msgs[0].type, proto::MsgType::kWheelCmd);
  EXPECT_EQ(msgs[0].seq, 0);
  EXPECT_EQ(msgs[1].seq, 1);
  EXPECT_EQ(msgs[0].wheel_cmd.w_radps, (std::array<float, 4>{1.0f, -2.5f, 0.0f, 4.0f}));
  EXPECT_EQ(msgs[0].wheel_cmd.flags, proto::kCmdFlagEnable);
  EXPECT_EQ(msgs[0].wheel_cmd.timeout_ms, 100);
  EXPECT_EQ(base.read(1.003).commands_sent, 2u);
}

TEST(SerialBase, ReadDecodesStatusIntoBaseStatus) {
  PtyMaster mcu;
  SerialBase base(options_for(mcu.slave_path()));
  proto::Status s;
  s.mcu_time_us = 123456;
  s.w_radps = {1.0f, 2.0f, 3.0f, -4.0f};
  s.force_n = {10.0f, -20.0f, 30.0f};
  s.flags = proto::kStatusFlagWatchdog | proto::kStatusFlagRemoteStop;
  s.rx_errors = 3;
  mcu.write(frame(s, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const BaseStatus st = base.read(5.0);
  EXPECT_TRUE(st.valid);
  EXPECT_TRUE(st.link_ok);
  EXPECT_EQ(st.t_received_s, 5.0);
  EXPECT_EQ(st.mcu_time_us, 123456u);
  EXPECT_EQ(st.w_meas_radps, (std::array<double, 4>{1.0, 2.0, 3.0, -4.0}));
  EXPECT_EQ(st.force_n, Vec3(10.0, -20.0, 30.0));
  EXPECT_FALSE(st.estop_active);
  EXPECT_TRUE(st.watchdog_tripped);
  EXPECT_FALSE(st.motor_fault);
  EXPECT_TRUE(st.remote_stop);
  EXPECT_EQ(st.rx_errors, 3u);
}

TEST(SerialBase, StatusSilenceBeyondLinkTimeoutIsALostLinkAndStopsMotion) {
  PtyMaster mcu;
  SerialBase base(options_for(mcu.slave_path()));  // link timeout 0.1 s
  mcu.write(frame(proto::Status{}, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_TRUE(base.read(10.0).link_ok);
  EXPECT_TRUE(base.read(10.1).link_ok);     // exactly the timeout: still fine
  EXPECT_FALSE(base.read(10.101).link_ok);  // silence beyond it: lost
  WheelCommand cmd;
  cmd.w_radps = {5.0, 5.0, 5.0, 5.0};
  cmd.enable = true;
  base.write(10.102, cmd);
  const auto msgs = decode(mcu.read_for(50));
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_EQ(msgs[0].wheel_cmd.flags, 0);  // enable withheld
  EXPECT_EQ(msgs[0].wheel_cmd.w_radps, (std::array<float, 4>{}));
}

TEST(SerialBase, NonFiniteCommandIsSentAsHoldAtZero) {
  PtyMaster mcu;
  SerialBase base(options_for(mcu.slave_path()));
  mcu.write(frame(proto::Status{}, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  base.read(1.0);
  WheelCommand cmd;
  cmd.w_radps = {1.0, std::nan(""), 1.0, 1.0};
  cmd.enable = true;
  cmd.estop = true;
  base.write(1.0, cmd);
  const auto msgs = decode(mcu.read_for(50));
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_EQ(msgs[0].wheel_cmd.flags, proto::kCmdFlagEstop);  // e-stop kept, enable dropped
  EXPECT_EQ(msgs[0].wheel_cmd.w_radps, (std::array<float, 4>{}));
}

TEST(SerialBase, CorruptFramesAndSeqGapsAreCountedSeparately) {
  PtyMaster mcu;
  SerialBase base(options_for(mcu.slave_path()));
  Bytes wire = frame(proto::Status{}, 0);
  Bytes bad = frame(proto::Status{}, 1);
  bad[6] ^= 0x40;  // bad CRC
  wire.insert(wire.end(), bad.begin(), bad.end());
  const Bytes junk{0x13, 0x37, 0x00};  // COBS error
  wire.insert(wire.end(), junk.begin(), junk.end());
  const Bytes f5 = frame(proto::Status{}, 5);  // 1..4 missing: 1 corrupted, 2..4 lost
  wire.insert(wire.end(), f5.begin(), f5.end());
  mcu.write(wire);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const BaseStatus st = base.read(1.0);
  EXPECT_EQ(st.host_rx_errors, 2u);
  EXPECT_EQ(st.host_lost_frames, 4u);
  EXPECT_TRUE(st.link_ok);
}

TEST(SerialBase, McuRxErrorCounterIsUnwrappedFrom16Bits) {
  PtyMaster mcu;
  SerialBase base(options_for(mcu.slave_path()));
  proto::Status s;
  s.rx_errors = 65530;
  mcu.write(frame(s, 0));
  s.rx_errors = 4;  // wrapped: 10 more
  mcu.write(frame(s, 1));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(base.read(1.0).rx_errors, 65540u);
}

TEST(SerialBase, PingRoundTripIsMeasuredFromThePong) {
  PtyMaster mcu;
  SerialBase base(options_for(mcu.slave_path()));
  const std::uint32_t nonce = base.ping(2.0);
  const auto msgs = decode(mcu.read_for(50));
  ASSERT_EQ(msgs.size(), 1u);
  ASSERT_EQ(msgs[0].type, proto::MsgType::kPing);
  EXPECT_EQ(msgs[0].ping.nonce, nonce);
  mcu.write(frame(proto::Pong{nonce, 777}, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  base.read(2.004);
  ASSERT_TRUE(base.last_rtt_s().has_value());
  EXPECT_NEAR(*base.last_rtt_s(), 0.004, 1e-12);  // injected times: 2.004 - 2.0
  EXPECT_EQ(base.last_pong_mcu_time_us(), 777u);
}

TEST(SerialBase, ReconnectsAfterTheDeviceComesBack) {
  LinkDir dir;
  auto mcu = std::make_unique<PtyMaster>();
  dir.point_to(mcu->slave_path());
  SerialBase base(options_for(dir.path()));
  mcu->write(frame(proto::Status{}, 200));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_TRUE(base.read(1.0).link_ok);
  mcu.reset();
  dir.remove();
  EXPECT_FALSE(base.read(1.01).link_ok);  // hang-up seen at once
  EXPECT_FALSE(base.connected());
  base.write(1.02, WheelCommand{});  // never throws while gone
  mcu = std::make_unique<PtyMaster>();
  dir.point_to(mcu->slave_path());
  base.read(1.5);  // reopens (0.2 s retry interval passed)
  ASSERT_TRUE(base.connected());
  mcu->write(frame(proto::Status{}, 0));  // the MCU restarted: seq from 0 is not a gap
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const BaseStatus st = base.read(1.51);
  EXPECT_TRUE(st.link_ok);
  EXPECT_EQ(st.host_lost_frames, 0u);
  EXPECT_EQ(base.port().reconnects(), 1u);
}

}  // namespace
}  // namespace canefollow

namespace canefollow {
namespace {

TEST(SerialBase, TakesPortBaudAndLinkTimeoutFromConfig) {
  PtyMaster mcu;
  Config config = default_config();
  config.base.serial.port = mcu.slave_path();
  config.safety.link_timeout_s = 0.05;
  SerialBase base(config);
  EXPECT_TRUE(base.connected());
  EXPECT_EQ(base.port().path(), mcu.slave_path());
  EXPECT_EQ(base.port().baud(), 921600);  // the config's default
  mcu.write(frame(proto::Status{}, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_TRUE(base.read(3.0).link_ok);
  EXPECT_TRUE(base.read(3.05).link_ok);
  EXPECT_FALSE(base.read(3.06).link_ok);  // 60 ms of silence > 50 ms
}

TEST(SerialBase, BadLinkTimeoutIsRejectedNamingTheKey) {
  Config config = default_config();
  config.base.serial.port = "/dev/null";
  config.safety.link_timeout_s = -1.0;
  try {
    SerialBase base(config);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("safety.link_timeout_s"), std::string::npos);
  }
}

// The give-up time (safety.link_giveup_s, docs/link.md): a link lost this long without coming
// back is given up; the program then ends its run. Times are the injected clock's, so the
// boundaries below are exact: lost at the hang-up seen at t = 1.01, given up from 1.01 + 1.
TEST(SerialBase, ALinkLostLongerThanTheGiveUpTimeIsGivenUpAndReported) {
  LinkDir dir;
  auto mcu = std::make_unique<PtyMaster>();
  dir.point_to(mcu->slave_path());
  SerialBaseOptions o = options_for(dir.path());
  o.link_giveup_s = 1.0;
  SerialBase base(o);
  mcu->write(frame(proto::Status{}, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_TRUE(base.read(1.0).link_ok);
  mcu.reset();  // the microcontroller's process killed: its end of the pty closes
  dir.remove();
  EXPECT_FALSE(base.read(1.01).link_ok);  // the hang-up: lost at 1.01
  EXPECT_FALSE(base.read(1.5).link_ok);   // reconnect attempts fail meanwhile
  EXPECT_FALSE(base.gave_up());
  base.read(2.0);
  EXPECT_FALSE(base.gave_up());  // 0.99 s
  EXPECT_EQ(base.loss_report(), "");
  base.read(2.011);
  EXPECT_TRUE(base.gave_up());
  const std::string report = base.loss_report();
  EXPECT_NE(report.find(dir.path()), std::string::npos) << report;
  EXPECT_NE(report.find("lost at t = 1.01 s"), std::string::npos) << report;
  EXPECT_NE(report.find("hang-up"), std::string::npos) << report;
  EXPECT_NE(report.find("safety.link_giveup_s = 1 s"), std::string::npos) << report;
  EXPECT_EQ(report.find('\n'), std::string::npos);  // one line
}

TEST(SerialBase, ALinkBackWithinTheGiveUpTimeIsNotGivenUp) {
  LinkDir dir;
  auto mcu = std::make_unique<PtyMaster>();
  dir.point_to(mcu->slave_path());
  SerialBaseOptions o = options_for(dir.path());
  o.link_giveup_s = 1.0;
  SerialBase base(o);
  mcu->write(frame(proto::Status{}, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_TRUE(base.read(1.0).link_ok);
  mcu.reset();
  dir.remove();
  EXPECT_FALSE(base.read(1.01).link_ok);
  mcu = std::make_unique<PtyMaster>();  // the microcontroller restarted
  dir.point_to(mcu->slave_path());
  base.read(1.9);  // reopens
  mcu->write(frame(proto::Status{}, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_TRUE(base.read(1.95).link_ok);
  // Silent again from 1.95: lost at 2.05 (the 0.1 s link timeout), a new second to give up.
  EXPECT_FALSE(base.read(2.5).link_ok);
  base.read(3.04);
  EXPECT_FALSE(base.gave_up());
  base.read(3.06);
  EXPECT_TRUE(base.gave_up());
  EXPECT_NE(base.loss_report().find("STATUS silent"), std::string::npos) << base.loss_report();
}

TEST(SerialBase, NoStatusEverIsGivenUpCountedFromTheFirstRead) {
  PtyMaster mcu;  // opens, but nothing answers
  SerialBaseOptions o = options_for(mcu.slave_path());
  o.link_giveup_s = 0.5;
  SerialBase base(o);
  base.read(5.0);
  base.read(5.49);
  EXPECT_FALSE(base.gave_up());
  base.read(5.5);
  EXPECT_TRUE(base.gave_up());
  EXPECT_NE(base.loss_report().find("no STATUS from the microcontroller"), std::string::npos)
      << base.loss_report();
}

TEST(SerialBase, BadGiveUpTimeIsRejectedNamingTheKey) {
  for (double bad : {0.0, -1.0, 61.0, std::nan("")}) {
    SerialBaseOptions o = options_for("/dev/null");
    o.link_giveup_s = bad;
    try {
      SerialBase base(o);
      ADD_FAILURE() << "no exception for " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("safety.link_giveup_s"), std::string::npos);
    }
  }
}

TEST(SerialBase, TakesTheGiveUpTimeFromConfig) {
  Config config = default_config();
  config.safety.link_giveup_s = 7.5;
  EXPECT_EQ(SerialBaseOptions::from_config(config).link_giveup_s, 7.5);
  EXPECT_EQ(SerialBaseOptions::from_config(default_config()).link_giveup_s, 2.0);
}

}  // namespace
}  // namespace canefollow
