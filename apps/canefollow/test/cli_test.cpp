// The command line of `canefollow` (spec/interfaces.md, "The program"): help, the printed
// configuration's round trip, exit status 2 with one line naming the option for bad input,
// and `detect` on real photographs.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "canefollow/perception/detector.hpp"
#include "e2e_util.hpp"

namespace canefollow::e2e {
namespace {

namespace fs = std::filesystem;

const fs::path kPhotos = fs::path(CANEFOLLOW_SHARED_DIR) / "testdata" / "apriltag-photos";

std::vector<fs::path> photos() {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(kPhotos))
    if (e.path().extension() == ".jpg") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string quoted(const fs::path& p) {
  std::string s = "'";
  s += p.string();
  s += '\'';
  return s;
}

TEST(Cli, HelpExitsZeroAndListsTheSubcommands) {
  const fs::path dir = fresh_dir("cli_help");
  const RunResult r = run_canefollow("--help", dir);
  EXPECT_EQ(r.status, 0) << r.err;
  for (const char* cmd : {"sim", "detect", "experiment", "run", "replay"})
    EXPECT_NE(r.out.find(cmd), std::string::npos) << "--help does not list " << cmd << ":\n"
                                                  << r.out;
}

TEST(Cli, PrintedConfigReadBackWithConfigPrintsTheSame) {
  const fs::path dir = fresh_dir("cli_print_config");
  const RunResult first = run_canefollow("sim --print-config", dir);
  ASSERT_EQ(first.status, 0) << first.err;
  // The defaults of spec/interfaces.md's key table appear in the print.
  for (const char* key : {"method:", "rate_hz:", "cameras:", "cutoff_hz:", "lost_timeout_s:"})
    EXPECT_NE(first.out.find(key), std::string::npos) << key;
  write_text(dir / "printed.yaml", first.out);
  const RunResult second = run_canefollow("sim --config printed.yaml --print-config", dir);
  ASSERT_EQ(second.status, 0) << second.err;
  EXPECT_EQ(second.out, first.out);
}

TEST(Cli, MethodOptionOverridesThePrintedConfig) {
  const fs::path dir = fresh_dir("cli_method_print");
  const RunResult r = run_canefollow("sim --method paper --print-config", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("method: paper"), std::string::npos) << r.out.substr(0, 400);
}

struct BadInput {
  const char* name;
  std::string args;       // after `sim`
  std::string config;     // written to bad.yaml when not empty
  std::string must_name;  // the option or key the one error line must name
};

void PrintTo(const BadInput& b, std::ostream* os) {
  *os << "sim " << b.args;
}

class CliBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(CliBadInput, ExitsTwoWithOneLineNamingTheOption) {
  const BadInput& b = GetParam();
  const fs::path dir = fresh_dir(std::string("cli_bad_") + b.name);
  if (!b.config.empty()) write_text(dir / "bad.yaml", b.config);
  const RunResult r =
      run_canefollow("sim --quiet --no-figures --duration 1 --out out " + b.args, dir);
  EXPECT_EQ(r.status, 2) << "sim " << b.args << "\nstderr: " << r.err;
  const std::vector<std::string> lines = nonempty_lines(r.err);
  ASSERT_EQ(lines.size(), 1u) << "stderr:\n" << r.err;
  EXPECT_NE(lines[0].find(b.must_name), std::string::npos)
      << "the error line does not name " << b.must_name << ": " << lines[0];
  EXPECT_TRUE(r.out.empty()) << r.out;
  // Nothing ran: no trial output was written.
  EXPECT_FALSE(fs::exists(dir / "out" / "log.csv"));
}

INSTANTIATE_TEST_SUITE_P(
    Sim, CliBadInput,
    ::testing::Values(
        BadInput{"subject", "--subject P9", "", "--subject"},
        BadInput{"ground", "--ground sand", "", "--ground"},
        BadInput{"method", "--method foo", "", "--method"},
        BadInput{"world", "--world perfect", "", "--world"},
        BadInput{"world_section", "--scenario bad.yaml",
                 "path:\n  - {type: line, length_m: 5}\nworld: {outliers: maybe}\n",
                 "world.outliers"},
        BadInput{"duration", "--duration -1", "", "--duration"},
        BadInput{"base", "--base bogus", "", "--base"},
        BadInput{"bench_image", "--scenario bench-velocity --sensing image", "", "--sensing"},
        BadInput{"scenario", "--scenario nosuch", "", "nosuch"},
        BadInput{"unknown_key", "--config bad.yaml", "filter:\n  cutof_hz: 5.0\n", "cutof_hz"},
        BadInput{"cutoff", "--config bad.yaml", "filter:\n  cutoff_hz: 100\n", "filter.cutoff_hz"},
        // Issue 13: accepted silently (-1 became 2^64 - 1, larger seeds saturated), or a hang.
        BadInput{"seed_negative", "--seed -1", "", "--seed"},
        BadInput{"seed_too_large", "--seed 18446744073709551616", "", "--seed"},
        BadInput{"duration_huge", "--duration 1e300", "", "--duration"},
        BadInput{"rate_huge", "--config bad.yaml", "rate_hz: 1e6\n", "rate_hz"},
        BadInput{"speed_huge", "--config bad.yaml", "limits: {max_speed_mps: 1e300}\n",
                 "limits.max_speed_mps"},
        // Passed the table and failed later (exit 1): the detector's range, termios rates.
        BadInput{"decimate", "--config bad.yaml", "detector: {decimate: 300}\n",
                 "detector.decimate"},
        BadInput{"baud", "--config bad.yaml", "base: {serial: {baud: 12345}}\n",
                 "base.serial.baud"},
        BadInput{"reacquire", "--config bad.yaml", "safety: {reacquire_s: 0}\n",
                 "safety.reacquire_s"},
        // A camera 2 rows high crashed libapriltag in image mode (exit 139).
        BadInput{"camera_height", "--sensing image --config bad.yaml",
                 "cameras:\n  - {name: a, width: 640, height: 2, fx: 300, fy: 300, cx: 319.5, "
                 "cy: 0.5, distortion: [0, 0, 0, 0, 0], X_body_cam: {xyz_m: [0, 0, 0.3], "
                 "rpy_deg: [-90, 0, 0]}}\n",
                 "cameras[0].height"},
        // A camera index beyond the config's cameras exited 1 without the file's name.
        BadInput{"scenario_camera", "--scenario bad.yaml",
                 "path:\n  - {type: line, length_m: 5}\nevents:\n"
                 "  - {type: camera_fail, t_s: 1, duration_s: 1, camera: 9}\n",
                 "bad.yaml: events[0].camera = 9"},
        BadInput{"scenario_duplicate", "--scenario bad.yaml",
                 "path:\n  - {type: line, length_m: 5}\npath:\n  - {type: line, length_m: 50}\n",
                 "duplicate key 'path'"},
        BadInput{"bench_tag_id", "--scenario bad.yaml",
                 "kind: bench-tag\nbench_tag:\n  tag_id: 7\n  motions:\n"
                 "    - {vx_mps: 0.1, duration_s: 1}\n",
                 "bench_tag.tag_id = 7"},
        BadInput{"out", "--out /proc/canefollow/x", "", "--out"}),
    [](const ::testing::TestParamInfo<BadInput>& p) { return std::string(p.param.name); });

// --duration -5 printed DBL_MAX in full (CLI::PositiveNumber's range): a short line now.
TEST(Cli, NegativeDurationMessageIsShort) {
  const fs::path dir = fresh_dir("cli_duration_negative");
  const RunResult r = run_canefollow("sim --duration -5", dir);
  EXPECT_EQ(r.status, 2);
  const std::vector<std::string> lines = nonempty_lines(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0],
            "canefollow: --duration: '-5' is not allowed; allowed: a number of seconds in (0, "
            "86400]");
}

TEST(Cli, UnknownSubcommandIsNamed) {
  const fs::path dir = fresh_dir("cli_unknown_subcommand");
  const RunResult r = run_canefollow("frobnicate --seed 3", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "canefollow: 'frobnicate' is not a subcommand; allowed: sim, detect, experiment, run, "
            "cameras, replay, calibrate\n");
}

// `--config FIFO` blocked in open() for ever, and a scenario FIFO too: both are refused
// (exit 2) before they are opened. The command runs under `timeout` so a regression fails
// instead of hanging the suite.
TEST(Cli, FifoConfigAndScenarioAreRefusedWithoutBlocking) {
  const fs::path dir = fresh_dir("cli_fifo");
  ASSERT_EQ(std::system(("mkfifo '" + (dir / "in.yaml").string() + "'").c_str()), 0);
  for (const char* option : {"--config", "--scenario"}) {
    SCOPED_TRACE(option);
    const RunResult r =
        run_canefollow(std::string("sim --quiet --no-figures --duration 1 ") + option + " in.yaml",
                       dir, "timeout 20 ");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("not a regular file (a FIFO)"), std::string::npos) << r.err;
  }
}

// `experiment --methods ""` ran no trial and exited 0.
TEST(CliExperiment, EmptyMethodsListIsRefused) {
  const fs::path dir = fresh_dir("cli_experiment_methods");
  const RunResult r = run_canefollow("experiment test1 --methods '' --out out --no-figures", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--methods: '' names no method"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "results.csv"));
}

// bench-velocity ran its whole 353 s profile whatever --duration said.
TEST(Cli, DurationCutsTheBenchVelocityScenario) {
  const fs::path dir = fresh_dir("cli_bench_duration");
  const RunResult r = run_canefollow(
      "sim --scenario bench-velocity --duration 0.5 --quiet --no-figures --json --out out", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const Json summary = Json::parse(r.out);
  EXPECT_LE(summary["duration_s"].number, 0.51);
}

/// The ids of a library test file (`id, (x0 y0), ...` per line).
std::vector<int> expected_ids(const fs::path& txt) {
  std::vector<int> ids;
  for (const std::string& line : nonempty_lines(read_text(txt))) ids.push_back(std::stoi(line));
  std::sort(ids.begin(), ids.end());
  return ids;
}

TEST(CliDetect, JsonOnTheLibraryPhotosGivesTheirFortySevenTags) {
  const fs::path dir = fresh_dir("cli_detect");
  // The reference detections were made by the library's own test with refine_edges off
  // (testdata/apriltag-photos/README.md); with refinement on (the default) the library itself
  // finds 46, missing one tag of 34085369442.
  std::string args = "detect --json --refine-edges off";
  const std::vector<fs::path> images = photos();
  ASSERT_EQ(images.size(), 3u);
  for (const fs::path& p : images) {
    args += ' ';
    args += quoted(p);
  }
  const RunResult r = run_canefollow(args, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const Json arr = Json::parse(r.out);
  ASSERT_EQ(arr.type, Json::Type::kArray);
  // 12 + 25 + 10 tags (testdata/apriltag-photos/README.md).
  // `detect` reports what the library accepts (up to 2 corrected bits, any decision margin),
  // like the library's own test; the robot's stricter filters are configuration.
  EXPECT_EQ(arr.items.size(), 47u);
  std::map<std::string, std::vector<int>> ids_by_file;
  for (const Json& d : arr.items) {
    EXPECT_EQ(d["family"].text, "tag36h11");
    EXPECT_EQ(d["corners"].items.size(), 4u);
    EXPECT_EQ(d["center"].items.size(), 2u);
    ids_by_file[d["file"].text].push_back(static_cast<int>(d["id"].number));
  }
  for (const fs::path& p : images) {
    std::vector<int> got = ids_by_file[p.string()];
    std::sort(got.begin(), got.end());
    fs::path txt = p;
    txt.replace_extension(".txt");
    EXPECT_EQ(got, expected_ids(txt)) << p.filename();
  }
}

TEST(CliDetect, CornersMatchTheLibraryWithEdgeRefinementOff) {
  // The library's own test: tag36h11, decimate 1, refine_edges off, corners within 0.1 px of
  // its own JPEG decoder's image; OpenCV's decoder differs slightly (measured: 11 tags within
  // 0.001 px, one at 0.106 px), so 0.15 px here.
  // The program reports OpenCV's pixel convention: the library's numbers minus
  // kAprilTagPixelOffset (0.5 px, perception/detector.hpp).
  const fs::path dir = fresh_dir("cli_detect_corners");
  const fs::path img = photos().front();
  const RunResult r = run_canefollow("detect --json --refine-edges off " + quoted(img), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const Json arr = Json::parse(r.out);
  fs::path txt = img;
  txt.replace_extension(".txt");
  const std::vector<std::string> lines = nonempty_lines(read_text(txt));
  ASSERT_EQ(arr.items.size(), lines.size());
  for (const std::string& line : lines) {
    std::string s = line;
    std::replace_if(
        s.begin(), s.end(), [](char c) { return c == ',' || c == '(' || c == ')'; }, ' ');
    std::istringstream in(s);
    int id = 0;
    double c[8];
    in >> id;
    for (double& v : c) in >> v;
    bool found = false;
    for (const Json& d : arr.items) {
      if (static_cast<int>(d["id"].number) != id) continue;
      double worst = 0.0;
      for (std::size_t k = 0; k < 4; ++k) {
        const Json& corner = d["corners"].items[k];
        worst = std::max(worst, std::abs(corner.items[0].number + kAprilTagPixelOffset - c[2 * k]));
        worst =
            std::max(worst, std::abs(corner.items[1].number + kAprilTagPixelOffset - c[2 * k + 1]));
      }
      if (worst < 0.15) found = true;
    }
    EXPECT_TRUE(found) << "no detection within 0.15 px of: " << line;
  }
}

// libapriltag segfaulted (exit 139) on an image 2 rows high or less after decimation: such an
// image is named with its size on stderr (exit 2) and the other images are still processed.
TEST(CliDetect, ImageTooSmallForTheDecimationIsNamedAndTheOthersProcessed) {
  const fs::path dir = fresh_dir("cli_detect_small");
  // Binary PGMs: 100x2 px, and 5x5 px (2 rows at decimate 1.5).
  write_text(dir / "wide.pgm", "P5 100 2 255\n" + std::string(200, '\x80'));
  write_text(dir / "tiny.pgm", "P5 5 5 255\n" + std::string(25, '\x80'));
  const fs::path good = photos().back();
  RunResult r = run_canefollow("detect --json wide.pgm " + quoted(good), dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("image 'wide.pgm' is 100x2 px: too small for --decimate 1 (allowed: at "
                       "least 8x8 px"),
            std::string::npos)
      << r.err;
  fs::path txt = good;
  txt.replace_extension(".txt");
  EXPECT_EQ(Json::parse(r.out).items.size(), expected_ids(txt).size());
  r = run_canefollow("detect --decimate 1.5 tiny.pgm", dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("image 'tiny.pgm' is 5x5 px: too small for --decimate 1.5 (allowed: at "
                       "least 12x12 px"),
            std::string::npos)
      << r.err;
}

TEST(CliDetect, UnreadableImageIsNamedAndExitsTwoAfterTheOthers) {
  const fs::path dir = fresh_dir("cli_detect_bad");
  write_text(dir / "broken.jpg", "this is not a JPEG\n");
  const fs::path good = photos().back();
  const RunResult r = run_canefollow("detect --json broken.jpg " + quoted(good), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("broken.jpg"), std::string::npos) << r.err;
  // The readable image was still processed.
  const Json arr = Json::parse(r.out);
  fs::path txt = good;
  txt.replace_extension(".txt");
  EXPECT_EQ(arr.items.size(), expected_ids(txt).size());
}

}  // namespace
}  // namespace canefollow::e2e
