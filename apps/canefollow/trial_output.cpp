#include "trial_output.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <stdexcept>

#include "canefollow/runtime/following_loop.hpp"

namespace canefollow {

namespace {

// Round-trip precision for doubles (spec/interfaces.md: "%.9g" or better), formatted by fmt
// (several times faster than printf for floating point).
void put_first(std::FILE* f, double v) {
  char buf[32];
  const auto end = std::isfinite(v) ? fmt::format_to_n(buf, sizeof buf, "{:.9g}", v).out
                                    : fmt::format_to_n(buf, sizeof buf, "nan").out;
  std::fwrite(buf, 1, static_cast<std::size_t>(end - buf), f);
}

void put(std::FILE* f, double v) {
  std::fputc(',', f);
  put_first(f, v);
}

template <std::size_t N>
void put(std::FILE* f, const std::array<double, N>& a) {
  for (double v : a) put(f, v);
}

std::FILE* open_or_throw(const std::filesystem::path& p) {
  std::FILE* f = std::fopen(p.c_str(), "w");
  if (f == nullptr)
    throw std::runtime_error(fmt::format("cannot write {}: {}", p.string(), std::strerror(errno)));
  std::setvbuf(f, nullptr, _IOFBF, 1 << 20);
  return f;
}

}  // namespace

TrialWriter::TrialWriter(const std::filesystem::path& dir) : dir_(dir) {
  std::filesystem::create_directories(dir_);
  log_ = open_or_throw(dir_ / "log.csv");
  try {
    detections_ = open_or_throw(dir_ / "detections.csv");
    timing_ = open_or_throw(dir_ / "timing.csv");
  } catch (...) {
    std::fclose(log_);
    if (detections_ != nullptr) std::fclose(detections_);
    throw;
  }
  std::fputs(
      "t_s,true_body_x_m,true_body_y_m,true_body_theta_rad,true_phc_x_m,true_phc_y_m,"
      "true_phc_theta_rad,true_left_x_m,true_left_y_m,true_left_theta_rad,true_right_x_m,"
      "true_right_y_m,true_right_theta_rad,raw_left_x_m,raw_left_y_m,raw_left_theta_rad,"
      "raw_right_x_m,raw_right_y_m,raw_right_theta_rad,raw_phc_x_m,raw_phc_y_m,"
      "raw_phc_theta_rad,est_phc_x_m,est_phc_y_m,est_phc_theta_rad,target_x_m,target_y_m,"
      "target_theta_rad,err_x_m,err_y_m,err_theta_rad,cmd_vx_mps,cmd_vy_mps,cmd_wz_radps,"
      "cmd_w1_radps,cmd_w2_radps,cmd_w3_radps,cmd_w4_radps,meas_w1_radps,meas_w2_radps,"
      "meas_w3_radps,meas_w4_radps,force_x_n,force_y_n,force_z_n,left_tags,right_tags,"
      "left_source,right_source,safety_state,robot_world_x_m,robot_world_y_m,"
      "robot_world_theta_rad,person_world_x_m,person_world_y_m,person_world_theta_rad,"
      "person_vel_est_x_mps,person_vel_est_y_mps,person_vel_est_wz_radps,odom_x_m,odom_y_m,"
      "odom_theta_rad,segment,"
      "detections_total,scored,t_capture_s,true_phc_capture_x_m,true_phc_capture_y_m,"
      "true_phc_capture_theta_rad,t_world_s,late_s,overrun,deadline_miss,"
      "capture_to_command_s,arrival_to_command_s\n",
      log_);
  std::fputs(
      "t_s,camera,tag_id,leg,used,p_body_tag_x_m,p_body_tag_y_m,p_body_tag_z_m,q_body_tag_w,"
      "q_body_tag_x,q_body_tag_y,q_body_tag_z,reproj_err_px,decision_margin,verdict,tick_t_s,"
      "hamming,c0_u_px,c0_v_px,c1_u_px,c1_v_px,c2_u_px,c2_v_px,c3_u_px,c3_v_px\n",
      detections_);
  std::fputs("t_s,read_s,detect_s,pose_s,fuse_s,control_s,write_s,total_s\n", timing_);
}

TrialWriter::~TrialWriter() {
  close_files();  // an error here has no one to report to: close() is the checked way
}

void TrialWriter::check(std::FILE* f, const char* name) {
  // errno still holds the failed write's error: the calls since (formatting into the stream's
  // buffer) do not set it on success.
  if (f != nullptr && std::ferror(f) != 0 && error_.empty())
    error_ = fmt::format("cannot write {}: {}", (dir_ / name).string(), std::strerror(errno));
}

void TrialWriter::write_log(const LogRow& r) {
  put_first(log_, r.t_s);
  put(log_, r.true_body);
  put(log_, r.true_phc);
  put(log_, r.true_left);
  put(log_, r.true_right);
  put(log_, r.raw_left);
  put(log_, r.raw_right);
  put(log_, r.raw_phc);
  put(log_, r.est_phc);
  put(log_, r.target);
  put(log_, r.err);
  put(log_, r.cmd_body);
  put(log_, r.cmd_w);
  put(log_, r.meas_w);
  put(log_, r.force);
  std::fprintf(log_, ",%d,%d,%s,%s,%s", r.left_tags, r.right_tags, r.left_source, r.right_source,
               r.safety_state);
  put(log_, r.robot_world);
  put(log_, r.person_world);
  put(log_, r.person_vel_est);
  put(log_, r.odom);
  std::fprintf(log_, ",%s,%d,%d", r.segment, r.detections_total, r.scored ? 1 : 0);
  put(log_, r.t_capture_s);
  put(log_, r.true_phc_capture);
  put(log_, r.t_world_s);
  put(log_, r.late_s);
  std::fprintf(log_, ",%d,%d", r.overrun ? 1 : 0, r.deadline_miss ? 1 : 0);
  put(log_, r.capture_to_command_s);
  put(log_, r.arrival_to_command_s);
  std::fputc('\n', log_);
  check(log_, "log.csv");
}

void TrialWriter::write_timing(const TimingRow& r) {
  put_first(timing_, r.t_s);
  put(timing_, r.stages_s);
  std::fputc('\n', timing_);
  check(timing_, "timing.csv");
}

void TrialWriter::write_detection(const DetectionRow& r) {
  put_first(detections_, r.t_s);
  std::fprintf(detections_, ",%d,%d,%s,%d", r.camera, r.tag_id, r.leg, r.used ? 1 : 0);
  put(detections_, r.p_body_tag);
  put(detections_, r.q_body_tag);
  put(detections_, r.reproj_err_px);
  put(detections_, r.decision_margin);
  std::fprintf(detections_, ",%s", r.verdict);
  put(detections_, r.tick_t_s);
  std::fprintf(detections_, ",%d", r.hamming);
  put(detections_, r.corners_px);
  std::fputc('\n', detections_);
  check(detections_, "detections.csv");
}

void TrialWriter::write_text(const std::string& name, const std::string& text) const {
  const auto path = dir_ / name;
  const auto tmp = dir_ / (name + ".tmp");
  std::ofstream out(tmp);
  out << text;
  out.close();  // the bytes reach the file here: check after, not before
  if (!out) {
    const std::string why = std::strerror(errno);
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error(fmt::format("cannot write {}: {}", path.string(), why));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot write {}: {}", path.string(), ec.message()));
}

void TrialWriter::flush() {
  if (log_ != nullptr && std::fflush(log_) != 0) check(log_, "log.csv");
  if (detections_ != nullptr && std::fflush(detections_) != 0) check(detections_, "detections.csv");
  if (timing_ != nullptr && std::fflush(timing_) != 0) check(timing_, "timing.csv");
}

void TrialWriter::close_files() {
  flush();
  if (log_ != nullptr && std::fclose(log_) != 0 && error_.empty())
    error_ = fmt::format("cannot write {}: {}", (dir_ / "log.csv").string(), std::strerror(errno));
  if (detections_ != nullptr && std::fclose(detections_) != 0 && error_.empty())
    error_ = fmt::format("cannot write {}: {}", (dir_ / "detections.csv").string(),
                         std::strerror(errno));
  if (timing_ != nullptr && std::fclose(timing_) != 0 && error_.empty())
    error_ =
        fmt::format("cannot write {}: {}", (dir_ / "timing.csv").string(), std::strerror(errno));
  log_ = detections_ = timing_ = nullptr;
}

void TrialWriter::close() {
  close_files();
  if (!error_.empty()) {
    std::string e;
    e.swap(error_);  // reported once
    throw std::runtime_error(e);
  }
}

std::filesystem::path new_run_dir(const std::filesystem::path& root, const std::string& stem) {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  localtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
  for (int k = 0;; ++k) {
    auto p = root /
             (k == 0 ? fmt::format("{}-{}", stamp, stem) : fmt::format("{}-{}-{}", stamp, stem, k));
    if (!std::filesystem::exists(p)) return p;
  }
}

LogRow loop_log_row(const TickRecord& rec, const Pose2& target) {
  const FusionOutput& fu = *rec.fusion;
  const TickCommand& cmd = *rec.command;
  const double nan = std::nan("");
  auto arr = [](const Pose2& p) { return std::array<double, 3>{p.x, p.y, p.theta}; };
  LogRow row;
  row.t_s = rec.t_s;
  row.true_body = row.true_phc = row.true_left = row.true_right = row.err = {nan, nan, nan};
  row.robot_world = row.person_world = {nan, nan, nan};
  row.raw_left = arr(fu.leg(Leg::kLeft).z);
  row.raw_right = arr(fu.leg(Leg::kRight).z);
  row.raw_phc = arr(fu.P_hc_raw);
  row.est_phc = arr(rec.est_phc);
  row.target = arr(target);
  row.cmd_body = {cmd.cmd_body.vx_mps, cmd.cmd_body.vy_mps, cmd.cmd_body.wz_radps};
  for (std::size_t i = 0; i < 4; ++i) {
    row.cmd_w[i] = rec.wheel_command.w_radps[i];
    row.meas_w[i] = rec.status.w_meas_radps[i];
  }
  row.force = {rec.status.force_n.x(), rec.status.force_n.y(), rec.status.force_n.z()};
  row.left_tags = fu.leg(Leg::kLeft).n_used;
  row.right_tags = fu.leg(Leg::kRight).n_used;
  row.left_source = to_string(fu.leg(Leg::kLeft).source);
  row.right_source = to_string(fu.leg(Leg::kRight).source);
  row.safety_state = to_string(cmd.state);
  row.person_vel_est = {rec.est_rate_body.x(), rec.est_rate_body.y(), rec.est_rate_body.z()};
  row.odom = arr(rec.X_odom_body);
  row.detections_total = rec.detections;
  row.late_s = rec.late_s;
  row.overrun = rec.overrun;
  row.deadline_miss = rec.timing.deadline_miss;
  row.capture_to_command_s = rec.timing.capture_to_command_s;
  row.arrival_to_command_s = rec.timing.arrival_to_command_s;
  return row;
}

TimingRow timing_row(const TickRecord& rec) {
  const TickTiming& t = rec.timing;
  return {rec.t_s, {t.read_s, t.detect_s, t.pose_s, t.fuse_s, t.control_s, t.write_s, t.total_s}};
}

void write_detections(TrialWriter& writer, const TickRecord& rec) {
  const FusionOutput& fu = *rec.fusion;
  for (std::size_t k = 0; k < fu.detections.size(); ++k) {
    const DetectionRecord& d = fu.detections[k];
    DetectionRow dr;
    dr.t_s = rec.t_estimate_s;
    dr.tick_t_s = rec.t_s;
    if (k < rec.poses.size()) {
      const TagDetection& det = rec.poses[k].detection;
      for (std::size_t c = 0; c < 4; ++c) {
        dr.corners_px[2 * c] = det.corners_px[c].x();
        dr.corners_px[2 * c + 1] = det.corners_px[c].y();
      }
      dr.hamming = det.hamming;
    }
    dr.camera = d.camera;
    dr.tag_id = d.tag_id;
    dr.leg = to_string(d.leg);
    dr.used = d.used;
    const Vec3 p = d.X_body_tag.translation();
    const Eigen::Quaterniond q(d.X_body_tag.linear());
    dr.p_body_tag = {p.x(), p.y(), p.z()};
    dr.q_body_tag = {q.w(), q.x(), q.y(), q.z()};
    dr.reproj_err_px = d.reproj_err_px;
    dr.decision_margin = d.decision_margin;
    dr.verdict = to_string(d.verdict);
    writer.write_detection(dr);
  }
}

}  // namespace canefollow
