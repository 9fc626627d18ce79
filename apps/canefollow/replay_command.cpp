// `canefollow replay DIR`: perception and fusion again over a recorded trial (a `sim` or
// `run` output folder). The tag detections of detections.csv (raw pixel corners, with their
// capture times) and the wheel speeds of log.csv are fed tick by tick through the same
// FollowingLoop, with the recorded configuration or another one (`--config`, `--method`), so
// methods and settings can be compared on identical inputs. Writes replay.csv (the estimates
// per tick) and prints the estimation errors where the log holds ground truth.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include "canefollow/config/config_yaml.hpp"
#include "canefollow/metrics/error_stats.hpp"
#include "canefollow/runtime/following_loop.hpp"
#include "commands.hpp"

namespace canefollow {

namespace {

/// A CSV file with a header, read whole (recorded trials are small enough: ~10 MB).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name, const std::string& file) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    throw UsageError(fmt::format("replay: {} has no column '{}'", file, name));
  }
};

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  std::stringstream ss(line);
  while (std::getline(ss, cur, ',')) out.push_back(cur);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

Csv read_csv(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) throw UsageError(fmt::format("replay: cannot read {}", p.string()));
  Csv csv;
  std::string line;
  if (!std::getline(in, line)) throw UsageError(fmt::format("replay: {} is empty", p.string()));
  csv.header = split_csv_line(line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    auto cells = split_csv_line(line);
    if (cells.size() == csv.header.size()) csv.rows.push_back(std::move(cells));
  }
  return csv;
}

double num(const std::string& s) {
  if (s == "nan" || s.empty()) return std::nan("");
  return std::strtod(s.c_str(), nullptr);
}

struct ReplayOptions {
  std::string dir, config_path, method, out;
};

int run_replay(const ReplayOptions& o) {
  const std::filesystem::path dir(o.dir);
  const std::string cfg_path =
      o.config_path.empty() ? (dir / "config.yaml").string() : o.config_path;
  if (!std::filesystem::exists(cfg_path))
    throw UsageError(fmt::format("replay: {} not found (give --config)", cfg_path));
  const Config cfg = load_config_with_method(cfg_path, o.method);
  const Csv log = read_csv(dir / "log.csv");
  const Csv det = read_csv(dir / "detections.csv");

  // Detections by tick.
  const int c_tick = det.col("tick_t_s", "detections.csv");
  const int c_t = det.col("t_s", "detections.csv");
  const int c_cam = det.col("camera", "detections.csv");
  const int c_id = det.col("tag_id", "detections.csv");
  const int c_ham = det.col("hamming", "detections.csv");
  const int c_dm = det.col("decision_margin", "detections.csv");
  const int c_c0 = det.col("c0_u_px", "detections.csv");
  std::map<std::string, std::vector<const std::vector<std::string>*>> by_tick;
  for (const auto& row : det.rows) by_tick[row[static_cast<std::size_t>(c_tick)]].push_back(&row);

  const int l_t = log.col("t_s", "log.csv");
  std::array<int, 4> l_w{};
  for (int i = 0; i < 4; ++i)
    l_w[static_cast<std::size_t>(i)] = log.col(fmt::format("meas_w{}_radps", i + 1), "log.csv");
  const int l_tx = log.col("true_phc_x_m", "log.csv"), l_ty = log.col("true_phc_y_m", "log.csv"),
            l_tth = log.col("true_phc_theta_rad", "log.csv");
  const int l_bx = log.col("true_body_x_m", "log.csv"), l_by = log.col("true_body_y_m", "log.csv"),
            l_bth = log.col("true_body_theta_rad", "log.csv");

  FollowingLoop loop(cfg);
  std::vector<CameraFrame> frames(cfg.cameras.size());
  const std::filesystem::path out =
      o.out.empty() ? dir / "replay.csv" : std::filesystem::path(o.out);
  std::ofstream csv(out);
  csv << "t_s,raw_left_x_m,raw_left_y_m,raw_left_theta_rad,raw_right_x_m,raw_right_y_m,"
         "raw_right_theta_rad,raw_phc_x_m,raw_phc_y_m,raw_phc_theta_rad,est_phc_x_m,est_phc_y_m,"
         "est_phc_theta_rad,left_tags,right_tags,left_source,right_source\n";
  ErrorAccumulator estimation, est_vs_body;
  long ticks = 0;
  for (const auto& row : log.rows) {
    const std::string& tick_key = row[static_cast<std::size_t>(l_t)];
    const double t_s = num(tick_key);
    for (std::size_t c = 0; c < frames.size(); ++c) {
      frames[c].camera = static_cast<int>(c);
      frames[c].has_image = false;
      frames[c].detections.clear();
      frames[c].t_capture_s = -1.0;
    }
    auto it = by_tick.find(tick_key);
    if (it != by_tick.end()) {
      for (const auto* d : it->second) {
        const int cam = static_cast<int>(num((*d)[static_cast<std::size_t>(c_cam)]));
        if (cam < 0 || cam >= static_cast<int>(frames.size())) continue;
        TagDetection td;
        td.camera = cam;
        td.tag_id = static_cast<int>(num((*d)[static_cast<std::size_t>(c_id)]));
        td.hamming = static_cast<int>(num((*d)[static_cast<std::size_t>(c_ham)]));
        td.decision_margin = num((*d)[static_cast<std::size_t>(c_dm)]);
        for (std::size_t k = 0; k < 4; ++k)
          td.corners_px[k] = Vec2(num((*d)[static_cast<std::size_t>(c_c0) + 2 * k]),
                                  num((*d)[static_cast<std::size_t>(c_c0) + 2 * k + 1]));
        td.center_px =
            0.25 * (td.corners_px[0] + td.corners_px[1] + td.corners_px[2] + td.corners_px[3]);
        frames[static_cast<std::size_t>(cam)].detections.push_back(td);
        frames[static_cast<std::size_t>(cam)].t_capture_s =
            num((*d)[static_cast<std::size_t>(c_t)]);
      }
    }
    std::vector<CameraFrame> present;
    for (const auto& f : frames)
      if (f.t_capture_s >= 0.0) present.push_back(f);
    BaseStatus st;
    st.valid = true;
    st.link_ok = true;
    for (std::size_t i = 0; i < 4; ++i) {
      const double w = num(row[static_cast<std::size_t>(l_w[i])]);
      st.w_meas_radps[i] = std::isfinite(w) ? w : 0.0;
    }
    const TickRecord& rec = loop.tick(t_s, present, st);
    const FusionOutput& fu = *rec.fusion;
    const auto& L = fu.leg(Leg::kLeft);
    const auto& R = fu.leg(Leg::kRight);
    csv << fmt::format(
        "{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}"
        ",{},{},{},{}\n",
        t_s, L.z.x, L.z.y, L.z.theta, R.z.x, R.z.y, R.z.theta, fu.P_hc_raw.x, fu.P_hc_raw.y,
        fu.P_hc_raw.theta, rec.est_phc.x, rec.est_phc.y, rec.est_phc.theta, L.n_used, R.n_used,
        to_string(L.source), to_string(R.source));
    const Pose2 true_phc{num(row[static_cast<std::size_t>(l_tx)]),
                         num(row[static_cast<std::size_t>(l_ty)]),
                         num(row[static_cast<std::size_t>(l_tth)])};
    const Pose2 true_body{num(row[static_cast<std::size_t>(l_bx)]),
                          num(row[static_cast<std::size_t>(l_by)]),
                          num(row[static_cast<std::size_t>(l_bth)])};
    estimation.add(true_phc.x - fu.P_hc_raw.x, true_phc.y - fu.P_hc_raw.y,
                   wrap_angle(true_phc.theta - fu.P_hc_raw.theta));
    est_vs_body.add(true_body.x - rec.est_phc.x, true_body.y - rec.est_phc.y,
                    wrap_angle(true_body.theta - rec.est_phc.theta));
    ++ticks;
  }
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
