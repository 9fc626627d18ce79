#pragma once
// canefollow-mcu --pty as a child process of a test: its first stdout line is the pty's path.
// Shared by the MCU's own end-to-end tests and the serial trial of `canefollow sim`; the
// including target defines CANEFOLLOW_MCU_BIN.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

extern char** environ;

namespace canefollow::test {

class McuProcess {
 public:
  /// `stderr_path`: a file for the child's standard error (its exit report), else the test's.
  explicit McuProcess(std::vector<std::string> extra_args = {},
                      const std::string& stderr_path = {}) {
    int out[2];
    if (::pipe(out) != 0) return;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&fa, out[0]);
    if (!stderr_path.empty()) {
      posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, stderr_path.c_str(),
                                       O_WRONLY | O_CREAT | O_TRUNC, 0644);
    }
    std::vector<std::string> args{CANEFOLLOW_MCU_BIN, "--pty", "--duration", "60"};
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, CANEFOLLOW_MCU_BIN, &fa, nullptr, argv.data(), environ) != 0) {
      pid_ = -1;
    }
    posix_spawn_file_actions_destroy(&fa);
    ::close(out[1]);
    // The first line on stdout is the pty path.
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
  ~McuProcess() { stop(); }
  // SIGTERM; returns the exit status (or -1).
  int stop() {
    if (pid_ <= 0) return exit_status_;
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return exit_status_;
  }
  void signal(int sig) { ::kill(pid_, sig); }
  const std::string& path() const { return path_; }
  bool running() const { return pid_ > 0 && !path_.empty(); }

 private:
  pid_t pid_ = -1;
  std::string path_;
  int exit_status_ = -1;
};

}  // namespace canefollow::test
