// `canefollow sim --base serial:PATH` against `canefollow-mcu --pty` (issue: the same trial with
// the wheels driven over the serial protocol, paced in real time): the loop's commands reach
// the microcontroller, none corrupted or lost on a clean line, and the person is followed.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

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

}  // namespace
}  // namespace canefollow::e2e
