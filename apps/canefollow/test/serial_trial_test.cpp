// `canefollow sim --base serial:PATH` against `canefollow-mcu --pty` (issue: the same trial with
// the wheels driven over the serial protocol, paced in real time): the loop's commands reach
// the microcontroller, none corrupted or lost on a clean line, and the person is followed.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "canefollow/config/config.hpp"
#include "e2e_util.hpp"
#include "lateness_probe.hpp"
#include "mcu_process.hpp"

namespace canefollow::e2e {
namespace {

TEST(SerialTrial, CommandsReachTheMcuUncorruptedAndThePersonIsFollowed) {
  const auto dir = fresh_dir("serial_trial");
  // canefollow-mcu's exit report (its late wakes) to a file; a probe of this machine's late
  // wakes beside the trial (lateness_probe.hpp).
  test::McuProcess mcu({}, (dir / "mcu_stderr.txt").string());
  ASSERT_FALSE(mcu.path().empty()) << "canefollow-mcu --pty printed no path";
  test::LatenessProbe probe;
  // 12 s of paper-path in real time: 2 s standing, then walking at P1's 1.02 m/s.
  const RunResult r = run_canefollow(
      "sim --base serial:" + mcu.path() + " --duration 12 --quiet --no-figures --out trial", dir);
  const test::Lateness late = probe.stop();
  mcu.stop();
  const double mcu_late_ms = test::late_ms_reported(read_text(dir / "mcu_stderr.txt"));
  std::printf(
      "[measured] sleeping threads woke up to %.1f ms late (%ld of %ld wakes over 5 ms), "
      "canefollow-mcu up to %.1f ms\n",
      late.max_ms, late.over_5ms, late.wakes, mcu_late_ms);
  // Two busy processes beside this trial on 2 cores: the user was lost (2.1 m mean error).
  // The loop stops the robot safely when its ticks come late, but a trial that could not run
  // in real time measures nothing about following: skipped, saying how late the machine was,
  // when a sleeping thread or canefollow-mcu woke more than 20 ms late (more than two of the
  // loop's ticks; a fifth of the link timeout), or the trial's loop ticked that late, or more
  // than 1 % of the probe's wakes were over 5 ms late. An idle machine: 1-16 ms at most, under
  // 1 % of wakes over 5 ms.
  // The trial's own loop statistics (summary.json "loop") count too: its latest tick.
  double loop_late_ms = -1.0;
  const std::filesystem::path summary = dir / "trial" / "summary.json";
  if (std::filesystem::exists(summary)) {
    const Json js = Json::parse(read_text(summary));
    if (js.has("loop")) loop_late_ms = js["loop"]["max_late_ms"].number;
  }
  if (late.max_ms > 20.0 || mcu_late_ms > 20.0 || loop_late_ms > 20.0 ||
      late.over_5ms * 100 > late.wakes) {
    GTEST_SKIP() << "[not measured] the machine could not keep real time: sleeping threads woke "
                 << "up to " << late.max_ms << " ms late (" << late.over_5ms << " of " << late.wakes
                 << " wakes over 5 ms), canefollow-mcu up to " << mcu_late_ms
                 << " ms, the trial's loop up to " << loop_late_ms << " ms (allowed 20 ms); exit "
                 << r.status;
  }
  ASSERT_EQ(r.status, 0) << r.err;
  const Json s = Json::parse(read_text(summary));
  const double frames = s["detection"]["frames"].number;
  const Json& link = s["link"];
  // At least 95 % of the loop's commands were sent and none was lost or corrupted on the way
  // back (a clean pty); the MCU counted no bad frame.
  EXPECT_GE(link["commands_sent"].number, 0.95 * frames);
  EXPECT_EQ(link["host_rx_errors"].number, 0.0);
  EXPECT_EQ(link["host_lost_frames"].number, 0.0);
  EXPECT_EQ(link["mcu_rx_errors"].number, 0.0);
  // The person is followed: mean Euclidean error against the true body pose under 6 cm
  // (measured 4.0 cm on an idle machine; the simulated base's trial of the same 12 s: 2-3 cm),
  // no safety event but the acquisition.
  EXPECT_LT(s["tracking"]["xy_mean_m"].number, 0.06);
  EXPECT_EQ(s["safety"]["events"].items.size(), 1u) << read_text(dir / "trial" / "summary.json");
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
  // (it read 110 m/s^2 before). Released 0.5 s later (SIGUSR1 toggles it) without a reset:
  // the e-stop stays latched (ISO 13850), the robot never follows again in the 2.5 s left
  // (under the old rule it followed again 0.5 s after the release).
  std::thread estop([&mcu] {
    std::this_thread::sleep_for(std::chrono::seconds(5));
    mcu.signal(SIGUSR1);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    mcu.signal(SIGUSR1);
  });
  const RunResult r = run_canefollow(
      "sim --base serial:" + mcu.path() + " --duration 8 --quiet --no-figures --out trial", dir);
  estop.join();
  ASSERT_EQ(r.status, 0) << r.err;
  const Json s = Json::parse(read_text(dir / "trial" / "summary.json"));
  bool estopped = false;
  bool released = false;
  bool resumed = false;
  for (const Json& e : s["safety"]["events"].items) {
    resumed = resumed || (estopped && e["to"].text != "estop");
    estopped = estopped || e["to"].text == "estop";
    released = released || e["cause"].text == "e-stop released (awaiting reset)";
  }
  ASSERT_TRUE(estopped) << read_text(dir / "trial" / "summary.json");
  EXPECT_TRUE(released) << read_text(dir / "trial" / "summary.json");
  EXPECT_FALSE(resumed) << read_text(dir / "trial" / "summary.json");
  EXPECT_GT(s["safety"]["max_speed_mps"].number, 0.5);
  EXPECT_LE(s["safety"]["max_accel_mps2"].number, default_config().limits.max_accel_mps2 + 1e-9);
}

TEST(SerialTrial, AKilledMicrocontrollerLeavesTheSimulatedWheelsBrakedNotDriving) {
  // kill -9 of canefollow-mcu 4.5 s in (3.6-4 s of the trial's time, after its start-up),
  // while the robot follows at walking speed (2 s standing, then 1.02 m/s). The world used to
  // go on applying the last reported wheel speeds (the robot "drove" 10.7 m on a longer run).
  // Now, once the link is seen lost (STATUS silent beyond safety.link_timeout_s: the loop's
  // "fault"), the simulated wheels brake as the firmware's watchdog would: from about
  // 1 m/s / 0.076 m = 13 rad/s at 400 rad/s^2, 33 ms, about 2 cm. Bounds: under 6 cm of travel
  // after the first "fault" tick (2 cm of ramp plus a tick or two of lag at 1 m/s), and at
  // rest from 0.3 s after it. Measured: 0.014-0.027 m after, 0 from 0.3 s on; with the world
  // applying the stale speeds, 2.5 m after and 2.2 m from 0.3 s on.
  test::McuProcess mcu({"--quiet"});
  ASSERT_FALSE(mcu.path().empty()) << "canefollow-mcu --pty printed no path";
  const auto dir = fresh_dir("serial_kill");
  std::thread killer([&mcu] {
    std::this_thread::sleep_for(std::chrono::milliseconds(4500));
    mcu.signal(SIGKILL);
  });
  const RunResult r = run_canefollow(
      "sim --base serial:" + mcu.path() + " --duration 6.5 --quiet --no-figures --out trial", dir);
  killer.join();
  // A lost link that does not come back may end the run early with exit 1; the log holds what
  // the world did until then.
  ASSERT_TRUE(r.status == 0 || r.status == 1) << r.status << " " << r.err;
  const Csv log = Csv::load(dir / "trial" / "log.csv");
  const std::vector<double> t = log.column("t_s");
  const std::vector<double> x = log.column("robot_world_x_m");
  const std::vector<double> y = log.column("robot_world_y_m");
  const std::vector<std::string> state = log.text_column("safety_state");
  // The kill's loss is the "fault" that lasts to the end of the log; a loaded machine can
  // add short ones before it (a stalled canefollow-mcu), which recover.
  std::size_t lost = t.size();
  while (lost > 0 && state[lost - 1] == "fault") --lost;
  ASSERT_LT(lost, t.size()) << "the log does not end in fault after the kill";
  const auto dist = [&](std::size_t a, std::size_t b) {
    return std::hypot(x[b] - x[a], y[b] - y[a]);
  };
  std::size_t before = lost;
  while (before > 0 && t[before] > t[lost] - 0.5) --before;
  std::size_t settled = lost;
  while (settled + 1 < t.size() && t[settled] < t[lost] + 0.3) ++settled;
  const std::size_t last = t.size() - 1;
  ASSERT_GT(t[last], t[lost] + 0.5) << "too little of the run after the link was lost";
  std::printf(
      "[measured] link lost at t = %.3f s: robot moved %.3f m in the 0.5 s before, %.4f m "
      "after (%.4f m from 0.3 s after to the end at %.2f s)\n",
      t[lost], dist(before, lost), dist(lost, last), dist(settled, last), t[last]);
  if (dist(before, lost) < 0.2) {
    // Nothing to brake: the robot was not following at walking speed when the link was lost
    // (a loaded machine: an earlier fault or a late start). This run cannot measure it.
    GTEST_SKIP() << "[not measured] the robot moved only " << dist(before, lost)
                 << " m in the 0.5 s before the link was lost";
  }
  EXPECT_LT(dist(lost, last), 0.06);
  EXPECT_LT(dist(settled, last), 0.001);
}

TEST(SerialTrial, ALinkLostForGoodEndsTheRunWithExitOneAndOneLine) {
  // kill -9 of canefollow-mcu 4 s in: the device is gone and never comes back. The serial
  // base reconnects for safety.link_giveup_s (2 s by default), then the run ends: the loop
  // stops (its last command disables the wheels), the output folder is closed with its
  // summary, and the program exits 1 with one line naming the port and the times. Before,
  // it ran on in "fault" to --duration and exited 0 with nothing on stderr.
  test::McuProcess mcu({"--quiet"});
  ASSERT_FALSE(mcu.path().empty()) << "canefollow-mcu --pty printed no path";
  const auto dir = fresh_dir("serial_giveup");
  std::thread killer([&mcu] {
    std::this_thread::sleep_for(std::chrono::seconds(4));
    mcu.signal(SIGKILL);
  });
  const RunResult r = run_canefollow(
      "sim --base serial:" + mcu.path() + " --duration 12 --quiet --no-figures --out trial", dir);
  killer.join();
  EXPECT_EQ(r.status, 1) << r.err;
  const std::vector<std::string> lines = nonempty_lines(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  const std::string& line = lines[0];
  EXPECT_NE(line.find("serial link to the microcontroller on " + mcu.path()), std::string::npos)
      << line;
  EXPECT_NE(line.find("safety.link_giveup_s = 2 s"), std::string::npos) << line;
  const std::size_t at = line.find("lost at t = ");
  ASSERT_NE(at, std::string::npos) << line;
  const double t_lost = std::strtod(line.c_str() + at + 12, nullptr);
  // The folder is complete: summary.json, and whole rows up to the end of the run, which
  // came 2 s after the loss (the give-up time, plus a tick), long before --duration.
  ASSERT_TRUE(std::filesystem::exists(dir / "trial" / "summary.json"));
  const Csv log = Csv::load(dir / "trial" / "log.csv");
  ASSERT_FALSE(log.rows.empty());
  EXPECT_EQ(log.rows.back().size(), log.header.size());
  const double t_last = log.num(log.rows.size() - 1, "t_s");
  std::printf("[measured] link lost at t = %.3f s, run ended at t = %.3f s\n", t_lost, t_last);
  EXPECT_GT(t_lost, 2.0);  // killed 4 s after the program's start
  EXPECT_GE(t_last - t_lost, 2.0 - 0.02);
  EXPECT_LE(t_last - t_lost, 2.0 + 0.1);
  EXPECT_EQ(log.rows.back()[log.col("safety_state")], "fault");
}

TEST(SerialTrial, APortThatCannotBeOpenedIsBadInput) {
  // It used to run the whole trial on a dead link and exit 0 with no message.
  const auto dir = fresh_dir("serial_noport");
  RunResult r = run_canefollow(
      "sim --base serial:/nonexistent/tty --duration 1 --quiet --no-figures --out trial", dir);
  EXPECT_EQ(r.status, 2);
  ASSERT_EQ(nonempty_lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("--base serial:/nonexistent/tty: cannot open /nonexistent/tty"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "trial" / "log.csv"));  // refused before the run
  // `canefollow run` checks the port before the cameras (none on this machine).
  write_text(dir / "robot.yaml", "base:\n  serial:\n    port: /nonexistent/tty\n");
  r = run_canefollow("run --config robot.yaml --duration 1 --quiet --out run", dir);
  EXPECT_EQ(r.status, 2);
  ASSERT_EQ(nonempty_lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("base.serial.port '/nonexistent/tty': cannot open"), std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace canefollow::e2e
