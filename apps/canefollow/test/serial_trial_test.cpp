// `canefollow sim --base serial:PATH` against `canefollow-mcu --pty` (issue: the same trial with
// the wheels driven over the serial protocol, paced in real time): the loop's commands reach
// the microcontroller, none corrupted or lost on a clean line, and the person is followed.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <string>
#include <thread>
#include <vector>

#include "canefollow/config/config.hpp"
#include "e2e_util.hpp"
#include "mcu_process.hpp"

namespace canefollow::e2e {
namespace {

TEST(SerialTrial, CommandsReachTheMcuUncorruptedAndThePersonIsFollowed) {
  test::McuProcess mcu({"--quiet"});
  ASSERT_FALSE(mcu.path().empty()) << "canefollow-mcu --pty printed no path";
  const auto dir = fresh_dir("serial_trial");
  // 12 s of paper-path in real time: 2 s standing, then walking at P1's 1.02 m/s.
  const RunResult r = run_canefollow(
      "sim --base serial:" + mcu.path() + " --duration 12 --quiet --no-figures --out trial", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const Json s = Json::parse(read_text(dir / "trial" / "summary.json"));
  const double frames = s["detection"]["frames"].number;
  const Json& link = s["link"];
  // At least 95 % of the loop's commands were sent and none was lost or corrupted on the way
  // back (a clean pty); the MCU counted no bad frame.
  EXPECT_GE(link["commands_sent"].number, 0.95 * frames);
  EXPECT_EQ(link["host_rx_errors"].number, 0.0);
  EXPECT_EQ(link["host_lost_frames"].number, 0.0);
  EXPECT_EQ(link["mcu_rx_errors"].number, 0.0);
  // The person is followed: mean Euclidean error against the true body pose under 10 cm
  // (measured 6 cm in a 20 s run).
  EXPECT_LT(s["tracking"]["xy_mean_m"].number, 0.10);
  // Paced in real time.
  EXPECT_GT(s["timing"]["wall_s"].number, 10.0);
}

TEST(SerialTrial, ARemoteStopCutsTheWheelsAndIsNotACommandedAcceleration) {
  test::McuProcess mcu({"--quiet"});
  ASSERT_FALSE(mcu.path().empty()) << "canefollow-mcu --pty printed no path";
  const auto dir = fresh_dir("serial_estop");
  // The remote e-stop (SIGUSR1 to canefollow-mcu) 5 s in, while the robot follows at walking
  // speed: the loop cuts the command at once (the microcontroller brakes the wheels), so the
  // logged command drops from about 1 m/s to 0 in one tick. That step is not an acceleration
  // the limits bound: summary.json's max_accel_mps2 counts steps to enabled commands only
  // (it read 110 m/s^2 before).
  std::thread estop([&mcu] {
    std::this_thread::sleep_for(std::chrono::seconds(5));
    mcu.signal(SIGUSR1);
  });
  const RunResult r = run_canefollow(
      "sim --base serial:" + mcu.path() + " --duration 7 --quiet --no-figures --out trial", dir);
  estop.join();
  ASSERT_EQ(r.status, 0) << r.err;
  const Json s = Json::parse(read_text(dir / "trial" / "summary.json"));
  bool estopped = false;
  for (const Json& e : s["safety"]["events"].items) estopped = estopped || e["to"].text == "estop";
  ASSERT_TRUE(estopped) << read_text(dir / "trial" / "summary.json");
  EXPECT_GT(s["safety"]["max_speed_mps"].number, 0.5);
  EXPECT_LE(s["safety"]["max_accel_mps2"].number, default_config().limits.max_accel_mps2 + 1e-9);
}

}  // namespace
}  // namespace canefollow::e2e
