// `canefollow sim --base serial:PATH` against `canefollow-mcu --pty` (issue: the same trial with
// the wheels driven over the serial protocol, paced in real time): the loop's commands reach
// the microcontroller, none corrupted or lost on a clean line, and the person is followed.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

#include "e2e_util.hpp"

extern char** environ;

namespace canefollow::e2e {
namespace {

/// canefollow-mcu --pty as a child process; its first stdout line is the pty's path.
class Mcu {
 public:
  Mcu() {
    int out[2];
    if (::pipe(out) != 0) return;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&fa, out[0]);
    std::vector<std::string> args{CANEFOLLOW_MCU_BIN, "--pty", "--duration", "60", "--quiet"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, CANEFOLLOW_MCU_BIN, &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    ::close(out[1]);
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    char c = 0;
    while (std::chrono::steady_clock::now() < end) {
      pollfd p{out[0], POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      if (::read(out[0], &c, 1) != 1 || c == '\n') break;
      path_ += c;
    }
    ::close(out[0]);
  }
  ~Mcu() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  const std::string& path() const { return path_; }

 private:
  pid_t pid_ = -1;
  std::string path_;
};

TEST(SerialTrial, CommandsReachTheMcuUncorruptedAndThePersonIsFollowed) {
  Mcu mcu;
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
