// `canefollow replay DIR`: perception and fusion again over a recorded trial (a `sim` or
// `run` output folder). The tag detections of detections.csv (raw pixel corners, with their
// capture times) and the wheel speeds of log.csv are fed tick by tick through the same
// FollowingLoop, with the recorded configuration or another one (`--config`, `--method`), so
// methods and settings can be compared on identical inputs. Writes replay.csv (the estimates
// per tick) and prints the estimation errors where the log holds ground truth.
#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "canefollow/config/config_yaml.hpp"
#include "canefollow/metrics/error_stats.hpp"
#include "canefollow/runtime/following_loop.hpp"
#include "commands.hpp"
#include "replay_io.hpp"

namespace canefollow {

namespace {

// Recorded trials are read whole; a file beyond this is refused (an hour at 120 Hz is about
// 0.3 GB of log.csv and 0.9 GB of detections.csv with eight detections per tick).
constexpr std::uintmax_t kMaxInputBytes = std::uintmax_t{2} << 30;

/// The text of one input file: a regular file (a FIFO or a device would block or never end)
/// of at most kMaxInputBytes.
std::string read_input(const std::filesystem::path& p) {
  std::error_code ec;
  const auto status = std::filesystem::status(p, ec);
  if (ec || !std::filesystem::exists(status))
    throw UsageError(fmt::format(
        "replay: {} not found (a trial folder has log.csv and detections.csv)", p.string()));
  if (!std::filesystem::is_regular_file(status))
    throw UsageError(fmt::format("replay: {} is not a regular file", p.string()));
  const std::uintmax_t size = std::filesystem::file_size(p, ec);
  if (ec || size > kMaxInputBytes)
    throw UsageError(fmt::format("replay: {} has {} bytes; allowed: at most {} bytes", p.string(),
                                 ec ? 0 : size, kMaxInputBytes));
  std::ifstream in(p, std::ios::binary);
  std::string text(static_cast<std::size_t>(size), '\0');
  if (!in || !in.read(text.data(), static_cast<std::streamsize>(size)))
    throw UsageError(fmt::format("replay: cannot read {}: {}", p.string(), std::strerror(errno)));
  return text;
}

/// One line on stderr for what was skipped, with its count.
void warn(const std::filesystem::path& file, std::size_t count, const std::string& what) {
  if (count > 0)
    fmt::print(stderr, "canefollow replay: warning: {}: {} {}\n", file.string(), count, what);
}

struct ReplayOptions {
  std::string dir, config_path, method, out;
};

using FilePtr = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;

/// The output CSV, opened before the replay runs: a path that cannot be written is bad input.
FilePtr open_output(const std::filesystem::path& out) {
  std::error_code ec;
  if (std::filesystem::is_directory(out, ec))
    throw UsageError(fmt::format("--out: {} is a directory; give a file path", out.string()));
  std::FILE* f = std::fopen(out.c_str(), "w");
  if (f == nullptr)
    throw UsageError(fmt::format("--out: cannot write {}: {}", out.string(), std::strerror(errno)));
  return FilePtr(f, &std::fclose);
}

int run_replay(const ReplayOptions& o) {
  const std::filesystem::path dir(o.dir);
  const std::string cfg_path =
      o.config_path.empty() ? (dir / "config.yaml").string() : o.config_path;
  if (!std::filesystem::exists(cfg_path))
    throw UsageError(fmt::format("replay: {} not found (give --config)", cfg_path));
  const Config cfg = load_config_with_method(cfg_path, o.method);
  const std::filesystem::path log_path = dir / "log.csv";
  const std::filesystem::path det_path = dir / "detections.csv";
  ReplayLog log;
  ReplayDetections det;
  try {
    log = parse_replay_log(read_input(log_path), log_path.string());
    det = parse_replay_detections(read_input(det_path), det_path.string());
  } catch (const ReplayInputError& e) {
    throw UsageError(fmt::format("replay: {}", e.what()));
  }
  if (log.rows.empty())
    throw UsageError(fmt::format("replay: {} has no ticks to replay", log_path.string()));
  warn(log_path, log.blank_lines, "blank lines skipped");
  warn(log_path, log.torn_last_row ? 1 : 0, "last row cut short (a run ended mid-write), skipped");
  warn(log_path, log.nan_wheel_speeds, "wheel speeds were nan, read as 0");
  warn(det_path, det.blank_lines, "blank lines skipped");
  warn(det_path, det.torn_last_row ? 1 : 0, "last row cut short (a run ended mid-write), skipped");

  FollowingLoop loop(cfg);
  std::vector<CameraFrame> frames(cfg.cameras.size());
  std::vector<bool> seen(cfg.cameras.size());
  const std::filesystem::path out =
      o.out.empty() ? dir / "replay.csv" : std::filesystem::path(o.out);
  FilePtr csv = open_output(out);
  // Written with fputs, whose failures leave the stream's error flag for the check at the end
  // (fmt::print would throw without the file's name).
  std::fputs(
      "t_s,raw_left_x_m,raw_left_y_m,raw_left_theta_rad,raw_right_x_m,raw_right_y_m,"
      "raw_right_theta_rad,raw_phc_x_m,raw_phc_y_m,raw_phc_theta_rad,est_phc_x_m,est_phc_y_m,"
      "est_phc_theta_rad,left_tags,right_tags,left_source,right_source\n",
      csv.get());
  ErrorAccumulator estimation, est_vs_body;
  long ticks = 0;
  // Both files are in tick order (the parsers refuse time running backwards): the detections
  // of each tick are the run of rows whose tick_t_s equals its t_s (the same text in both
  // files, so the same double).
  std::size_t next_det = 0;
  std::size_t orphans = 0, unknown_camera = 0;
  for (const ReplayLogRow& row : log.rows) {
    for (std::size_t c = 0; c < frames.size(); ++c) {
      frames[c].camera = static_cast<int>(c);
      frames[c].has_image = false;
      frames[c].detections.clear();
      seen[c] = false;
    }
    for (; next_det < det.rows.size() && det.rows[next_det].tick_t_s <= row.t_s; ++next_det) {
      const ReplayDetection& d = det.rows[next_det];
      if (d.tick_t_s < row.t_s) {
        ++orphans;
        continue;
      }
      if (static_cast<std::size_t>(d.camera) >= frames.size()) {
        ++unknown_camera;
        continue;
      }
      TagDetection td;
      td.camera = d.camera;
      td.tag_id = d.tag_id;
      td.hamming = d.hamming;
      td.decision_margin = d.decision_margin;
      for (std::size_t k = 0; k < 4; ++k)
        td.corners_px[k] = Vec2(d.corners_px[2 * k], d.corners_px[2 * k + 1]);
      td.center_px =
          0.25 * (td.corners_px[0] + td.corners_px[1] + td.corners_px[2] + td.corners_px[3]);
      const auto cam = static_cast<std::size_t>(d.camera);
      frames[cam].detections.push_back(td);
      frames[cam].t_capture_s = d.t_s;
      seen[cam] = true;
    }
    std::vector<CameraFrame> present;
    for (std::size_t c = 0; c < frames.size(); ++c)
      if (seen[c]) present.push_back(frames[c]);
    BaseStatus st;
    st.valid = true;
    st.link_ok = true;
    for (std::size_t i = 0; i < 4; ++i) st.w_meas_radps[i] = row.meas_w_radps[i];
    const TickRecord& rec = loop.tick(row.t_s, present, st);
    const FusionOutput& fu = *rec.fusion;
    const auto& L = fu.leg(Leg::kLeft);
    const auto& R = fu.leg(Leg::kRight);
    const std::string line = fmt::format(
        "{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}"
        ",{},{},{},{}\n",
        row.t_s, L.z.x, L.z.y, L.z.theta, R.z.x, R.z.y, R.z.theta, fu.P_hc_raw.x, fu.P_hc_raw.y,
        fu.P_hc_raw.theta, rec.est_phc.x, rec.est_phc.y, rec.est_phc.theta, L.n_used, R.n_used,
        to_string(L.source), to_string(R.source));
    std::fputs(line.c_str(), csv.get());
    const Pose2 true_phc{row.true_phc[0], row.true_phc[1], row.true_phc[2]};
    const Pose2 true_body{row.true_body[0], row.true_body[1], row.true_body[2]};
    estimation.add(true_phc.x - fu.P_hc_raw.x, true_phc.y - fu.P_hc_raw.y,
                   wrap_angle(true_phc.theta - fu.P_hc_raw.theta));
    est_vs_body.add(true_body.x - rec.est_phc.x, true_body.y - rec.est_phc.y,
                    wrap_angle(true_body.theta - rec.est_phc.theta));
    ++ticks;
  }
  orphans += det.rows.size() - next_det;
  // The replay is done; it succeeded only if every byte of replay.csv reached the file.
  const bool write_failed = std::fflush(csv.get()) != 0 || std::ferror(csv.get()) != 0;
  const int write_errno = errno;
  const bool close_failed = std::fclose(csv.release()) != 0;
  if (write_failed || close_failed)
    throw std::runtime_error(fmt::format("replay: cannot write {}: {}", out.string(),
                                         std::strerror(write_failed ? write_errno : errno)));
  warn(det_path, orphans, "detections belong to no tick of log.csv, skipped");
  warn(det_path, unknown_camera,
       fmt::format("detections name a camera the configuration does not have (it has {}), "
                   "skipped",
                   frames.size()));
  fmt::print("canefollow replay: {} ticks of {} with method {}\n  wrote {}\n", ticks, dir.string(),
             cfg.method == Method::kPaper ? "paper" : "improved", out.string());
  const ErrorStats e = estimation.stats();
  const ErrorStats b = est_vs_body.stats();
  if (e.samples > 0) {
    fmt::print(
        "  raw P_hc vs true point-foot:  x {:.2f} cm, y {:.2f} cm, theta {:.2f} deg, |xy| {:.2f} "
        "cm ({} ticks)\n",
        100 * e.x_mean_abs_m, 100 * e.y_mean_abs_m, e.theta_mean_abs_deg, 100 * e.xy_mean_m,
        e.samples);
    fmt::print(
        "  controller's estimate vs true body: x {:.2f} cm, y {:.2f} cm, theta {:.2f} deg, |xy| "
        "{:.2f} cm\n",
        100 * b.x_mean_abs_m, 100 * b.y_mean_abs_m, b.theta_mean_abs_deg, 100 * b.xy_mean_m);
  } else {
    fmt::print("  (no ground truth in the log: a recording of the real robot)\n");
  }
  return 0;
}

}  // namespace

void add_replay_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ReplayOptions>();
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "Runs perception and fusion again over a recorded trial (its detections.csv and "
      "log.csv), with its configuration or another one");
  cmd->add_option("DIR", o->dir, "A trial's output folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--config", o->config_path,
                  "Configuration to replay with (default DIR/config.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--method", o->method, "Overrides the configuration's method")
      ->check(CLI::IsMember({"paper", "improved"}));
  cmd->add_option("--out", o->out, "Output CSV (default DIR/replay.csv)");
  cmd->callback([o, &exit_code]() { exit_code = run_replay(*o); });
}

}  // namespace canefollow
