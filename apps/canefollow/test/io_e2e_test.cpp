// The program's inputs and outputs under damage and failure (issue 13): `replay` on damaged
// trial folders, writes that fail (an --out that cannot be written, a full disk under stdout),
// and a hang-up in the middle of a trial. Bad input exits 2 with one line naming the file,
// line, column and value; a failed write exits 1 naming the path and the error, and nothing
// reports success for it; SIGHUP ends a trial like SIGTERM, its folder complete.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "e2e_util.hpp"

extern char** environ;

namespace canefollow::e2e {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

/// One short trial's folder, made once per test process and copied for each damage.
const std::filesystem::path& recorded_trial() {
  static const std::filesystem::path dir = [] {
    const auto d = fresh_dir("io_trial");
    const RunResult r =
        run_canefollow("sim --scenario straight --duration 3 --quiet --no-figures --out trial", d);
    if (r.status != 0) throw std::runtime_error("the trial failed: " + r.err);
    return d / "trial";
  }();
  return dir;
}

/// A copy of the recorded trial with one file replaced by `edit(its text)`.
template <class F>
std::filesystem::path damaged(const std::string& name, const std::string& file, F&& edit) {
  const auto dir = fresh_dir("io_" + name);
  std::filesystem::copy(recorded_trial(), dir / "trial", std::filesystem::copy_options::recursive);
  write_text(dir / "trial" / file, edit(read_text(dir / "trial" / file)));
  return dir;
}

/// The start of line `n` (1-based) of a text.
std::size_t line_start(const std::string& text, int n) {
  std::size_t at = 0;
  for (int i = 1; i < n; ++i) at = text.find('\n', at) + 1;
  return at;
}

/// Replaces cell `col` (0-based) of line `n`.
std::string set_cell(std::string text, int n, int col, const std::string& value) {
  std::size_t a = line_start(text, n);
  for (int i = 0; i < col; ++i) a = text.find(',', a) + 1;
  const std::size_t b = text.find_first_of(",\n", a);
  return text.replace(a, b - a, value);
}

int stderr_lines(const RunResult& r) {
  return static_cast<int>(nonempty_lines(r.err).size());
}

TEST(ReplayIo, AnIntactTrialReplaysAllItsTicks) {
  const auto dir = damaged("intact", "config.yaml", [](std::string s) { return s; });
  const RunResult r = run_canefollow("replay trial", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::size_t ticks = nonempty_lines(read_text(recorded_trial() / "log.csv")).size() - 1;
  EXPECT_GT(ticks, 300u);  // 3 s at 120 Hz
  EXPECT_THAT(r.out, HasSubstr(std::to_string(ticks) + " ticks"));
  EXPECT_EQ(r.err, "");
}

TEST(ReplayIo, ANonNumberIsRefusedNamingFileLineColumnAndValue) {
  // The former reader took "abc" for 0 (strtod) and replayed on.
  const auto dir = damaged("nonnumber", "log.csv",
                           [](const std::string& s) { return set_cell(s, 7, 0, "abc"); });
  const RunResult r = run_canefollow("replay trial", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(stderr_lines(r), 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("trial/log.csv:7: column t_s: 'abc' is not a number"));
  EXPECT_THAT(r.out, Not(HasSubstr("wrote")));
}

TEST(ReplayIo, ShortRowsInsideTheLogAreRefused) {
  // Every other row cut to 40 characters: the former reader dropped them silently (301 of
  // 601 ticks replayed as if the trial had been recorded so).
  const auto dir = damaged("short", "log.csv", [](const std::string& s) {
    std::string out;
    int n = 0;
    for (const std::string& line : nonempty_lines(s))
      out += (++n % 2 == 0 && n > 1 ? line.substr(0, 40) : line) + "\n";
    return out;
  });
  const RunResult r = run_canefollow("replay trial", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("trial/log.csv:2: the row has"));
}

TEST(ReplayIo, TimeRunningBackwardsIsRefused) {
  const auto dir = damaged("backwards", "log.csv",
                           [](const std::string& s) { return set_cell(s, 10, 0, "0.01"); });
  const RunResult r = run_canefollow("replay trial", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("trial/log.csv:10: column t_s: '0.01' is not after"));
}

TEST(ReplayIo, ANanCameraIndexIsRefused) {
  // It was cast to int: undefined behaviour.
  const auto dir = damaged("nancam", "detections.csv",
                           [](const std::string& s) { return set_cell(s, 3, 1, "nan"); });
  const RunResult r = run_canefollow("replay trial", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("trial/detections.csv:3: column camera: 'nan' is not an integer"));
}

TEST(ReplayIo, ALastRowCutShortIsSkippedWithAWarning) {
  // A run killed mid-write: the last row has no line end and lacks its last cells.
  const auto dir = damaged("torn", "log.csv", [](const std::string& s) {
    const std::string body = s.substr(0, s.size() - 1);  // without the last line end
    const std::size_t last = body.rfind('\n') + 1;       // where the last row starts
    return body.substr(0, last + (body.size() - last) / 2);
  });
  const RunResult r = run_canefollow("replay trial", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::size_t ticks = nonempty_lines(read_text(recorded_trial() / "log.csv")).size() - 1;
  EXPECT_THAT(r.out, HasSubstr(std::to_string(ticks - 1) + " ticks"));
  EXPECT_THAT(r.err, HasSubstr("log.csv: 1 last row cut short"));
}

TEST(ReplayIo, AFolderWithoutItsFilesOrWithAFifoIsRefused) {
  auto dir = damaged("nofile", "config.yaml", [](std::string s) { return s; });
  std::filesystem::remove(dir / "trial" / "detections.csv");
  RunResult r = run_canefollow("replay trial", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("detections.csv not found"));
  // A FIFO would block the reader for ever.
  dir = damaged("fifo", "config.yaml", [](std::string s) { return s; });
  std::filesystem::remove(dir / "trial" / "log.csv");
  ASSERT_EQ(::mkfifo((dir / "trial" / "log.csv").c_str(), 0600), 0);
  r = run_canefollow("replay trial", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("log.csv is not a regular file"));
}

TEST(ReplayIo, AnOutThatCannotBeWrittenIsRefusedAndNothingClaimsItWasWritten) {
  const auto dir = damaged("badout", "config.yaml", [](std::string s) { return s; });
  // A directory and a path that cannot be created: bad input, before anything runs.
  for (const char* out : {"/tmp", "/proc/x"}) {
    const RunResult r = run_canefollow(std::string("replay trial --out ") + out, dir);
    EXPECT_EQ(r.status, 2) << out;
    EXPECT_EQ(stderr_lines(r), 1) << r.err;
    EXPECT_THAT(r.err, HasSubstr(std::string("--out: ")));
    EXPECT_THAT(r.err, HasSubstr(out));
    EXPECT_THAT(r.out, Not(HasSubstr("wrote")));
  }
  // A file whose writes fail (a full disk): exit 1 naming it and the error.
  const RunResult r = run_canefollow("replay trial --out /dev/full", dir);
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.err, HasSubstr("cannot write /dev/full: No space left on device"));
  EXPECT_THAT(r.out, Not(HasSubstr("wrote")));
}

TEST(WriteFailure, SimWithStdoutOnAFullDiskExitsOne) {
  // The summary table goes to stdout; on /dev/full its flush at exit fails (it used to exit
  // 0, the failure unseen).
  const auto dir = fresh_dir("io_stdout_full");
  const std::string cmd = "cd '" + dir.string() +
                          "' && '" CANEFOLLOW_BIN
                          "' sim --scenario straight --duration 1 --quiet --no-figures --out t "
                          ">/dev/full 2>err.txt";
  const int raw = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 1);
  EXPECT_THAT(read_text(dir / "err.txt"),
              HasSubstr("cannot write the standard output: No space left on device"));
}

TEST(WriteFailure, ExperimentResultsOnAFullDiskExitOneNamingTheFile) {
  // results.csv is a symbolic link to /dev/full: the text fits the stream's buffer, so only
  // the check after closing it sees the failure (it used to go unseen, exit 0).
  const auto dir = fresh_dir("io_results_full");
  std::filesystem::create_directories(dir / "ex");
  std::filesystem::create_symlink("/dev/full", dir / "ex" / "results.csv");
  const RunResult r = run_canefollow("experiment test2 --out ex --no-figures", dir);
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.err, HasSubstr("cannot write ex/results.csv: No space left on device"));
}

/// `canefollow ARGS...` as a child process (for signals).
pid_t spawn_canefollow(const std::vector<std::string>& args, const std::filesystem::path& dir) {
  std::vector<std::string> all{CANEFOLLOW_BIN};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, (dir / "stdout.txt").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, (dir / "stderr.txt").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  if (posix_spawn(&pid, CANEFOLLOW_BIN, &fa, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

TEST(Signals, AHangUpEndsATrialLikeSigtermWithItsSummaryAndWholeRows) {
  // A trial far longer than the test (3000 s of simulated time); SIGHUP once its log has
  // been flushed a few times (every simulated second). It used to kill the program: no
  // summary.json, and log.csv cut in the middle of a row.
  const auto dir = fresh_dir("io_sighup");
  const auto out = dir / "trial";
  const pid_t pid = spawn_canefollow({"sim", "--scenario", "straight", "--duration", "3000",
                                      "--quiet", "--no-figures", "--out", out.string()},
                                     dir);
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  std::error_code ec;
  while (std::chrono::steady_clock::now() < deadline &&
         !(std::filesystem::file_size(out / "log.csv", ec) > 300000 && !ec))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(pid, SIGHUP);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  ASSERT_TRUE(std::filesystem::exists(out / "summary.json"));
  const Json s = Json::parse(read_text(out / "summary.json"));
  EXPECT_TRUE(s["interrupted"].boolean);
  const std::string log = read_text(out / "log.csv");
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back(), '\n');
  const Csv csv = Csv::load(out / "log.csv");
  ASSERT_GT(csv.rows.size(), 100u);
  EXPECT_EQ(csv.rows.back().size(), csv.header.size());
  EXPECT_EQ(static_cast<double>(csv.rows.size()), s["detection"]["frames"].number);
}

}  // namespace
}  // namespace canefollow::e2e
