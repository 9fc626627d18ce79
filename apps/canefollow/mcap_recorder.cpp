#include "mcap_recorder.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string_view>

#include "canefollow/metrics/error_stats.hpp"
#include "canefollow/runtime/following_loop.hpp"
#include "trial_output.hpp"

namespace canefollow {
namespace {

namespace r2 = mcap::ros2;

// The wheels in the order of kinematics' Wheel enum (w_radps[0..3]).
constexpr std::string_view kWheelNames[4] = {"rear_right_wheel", "rear_left_wheel",
                                             "front_left_wheel", "front_right_wheel"};

std::uint64_t to_ns(double t_s) {
  return std::isfinite(t_s) && t_s > 0.0 ? static_cast<std::uint64_t>(std::llround(t_s * 1e9)) : 0u;
}

bool finite(const std::array<double, 3>& a) {
  return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]);
}

r2::TransformStamped planar(r2::Time stamp, std::string_view parent, std::string_view child,
                            double x, double y, double theta) {
  return {stamp, parent, child, {x, y, 0.0}, r2::quaternion_from_yaw(theta)};
}

r2::TransformStamped spatial(r2::Time stamp, std::string_view parent, std::string_view child,
                             const Pose3& X) {
  const Eigen::Quaterniond q(X.linear());
  const Vec3 p = X.translation();
  return {stamp, parent, child, {p.x(), p.y(), p.z()}, {q.x(), q.y(), q.z(), q.w()}};
}

}  // namespace

McapRecorder::McapRecorder(const std::filesystem::path& path, const Config& cfg, bool simulated)
    : path_(path), cfg_(cfg), simulated_(simulated) {
  // A large buffer: each tick writes a dozen small messages.
  file_buffer_.resize(std::size_t{1} << 20);
  file_.rdbuf()->pubsetbuf(file_buffer_.data(), static_cast<std::streamsize>(file_buffer_.size()));
  file_.open(path, std::ios::binary | std::ios::trunc);
  if (!file_)
    throw std::runtime_error(
        fmt::format("cannot write {}: {}", path.string(), std::strerror(errno)));
  // Indexed, in uncompressed chunks of 1 MiB (about 3.5 s of a trial): players seek in it.
  writer_ = std::make_unique<mcap::Writer>(file_, "ros2", "canefollow", std::size_t{1} << 20);
  std::array<std::uint16_t, 16> schema_ids{};  // by the kTypes index below
  static constexpr const char* kTypes[] = {"tf2_msgs/msg/TFMessage",
                                           "sensor_msgs/msg/CameraInfo",
                                           "geometry_msgs/msg/PoseStamped",
                                           "geometry_msgs/msg/TwistStamped",
                                           "geometry_msgs/msg/Vector3Stamped",
                                           "sensor_msgs/msg/JointState",
                                           "geometry_msgs/msg/WrenchStamped",
                                           "visualization_msgs/msg/MarkerArray",
                                           "rcl_interfaces/msg/Log"};
  for (std::size_t i = 0; i < std::size(kTypes); ++i)
    schema_ids[i] = writer_->add_schema(kTypes[i], "ros2msg", r2::ros2msg_schema(kTypes[i]));
  auto channel = [this, &schema_ids](std::size_t type, const std::string& topic) {
    return writer_->add_channel(schema_ids[type], topic, "cdr");
  };
  ch_tf_ = channel(0, "/tf");
  ch_tf_static_ = channel(0, "/tf_static");
  for (const CameraConfig& c : cfg_.cameras) {
    ch_camera_info_.push_back(channel(1, "/" + c.name + "/camera_info"));
    optical_frames_.push_back(c.name + "_optical");
  }
  ch_pose_ = channel(2, "/person/pose");
  ch_twist_ = channel(3, "/person/twist");
  if (simulated_) ch_error_ = channel(4, "/tracking/error");
  ch_error_self_ = channel(4, "/tracking/error_self");
  ch_cmd_body_ = channel(3, "/base/cmd_body");
  ch_wheels_cmd_ = channel(5, "/wheels/command");
  ch_wheels_meas_ = channel(5, "/wheels/measured");
  ch_wrench_ = channel(6, "/handle/wrench");
  ch_detections_ = channel(7, "/detections");
  ch_log_ = channel(8, "/rosout");
  tf_.reserve(16);
  markers_.reserve(64);
}

McapRecorder::~McapRecorder() {
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor reports nothing
  }
}

void McapRecorder::write(std::uint16_t channel, std::uint64_t t_ns) {
  writer_->write_message(channel, t_ns, t_ns, cdr_.data());
}

void McapRecorder::log(std::uint64_t t_ns, std::uint8_t level, const char* name,
                       const std::string& msg) {
  r2::Log l;
  l.stamp = r2::time_from_ns(t_ns);
  l.level = level;
  l.name = name;
  l.msg = msg;
  l.file = "";
  l.function = "";
  r2::encode_log(cdr_, l);
  write(ch_log_, t_ns);
}

// The static frames and the cameras' calibration: at the start and each second, so that a
// player that opens the file in the middle finds them.
void McapRecorder::write_static(std::uint64_t t_ns) {
  const r2::Time stamp = r2::time_from_ns(t_ns);
  tf_.clear();
  for (std::size_t i = 0; i < cfg_.cameras.size(); ++i)
    tf_.push_back(spatial(stamp, "base_link", optical_frames_[i], cfg_.cameras[i].X_body_cam()));
  const Pose2 target = cfg_.target_body();
  tf_.push_back(planar(stamp, "base_link", "target", target.x, target.y, target.theta));
  r2::encode_tf_message(cdr_, tf_);
  write(ch_tf_static_, t_ns);
  for (std::size_t i = 0; i < cfg_.cameras.size(); ++i) {
    const CameraConfig& c = cfg_.cameras[i];
    r2::CameraInfo info;
    info.stamp = stamp;
    info.frame_id = optical_frames_[i];
    info.width = static_cast<std::uint32_t>(c.width);
    info.height = static_cast<std::uint32_t>(c.height);
    info.distortion_model = "plumb_bob";  // OpenCV [k1, k2, p1, p2, k3]
    info.d = c.distortion;
    info.k = {c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0};
    info.r = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
    info.p = {c.fx, 0.0, c.cx, 0.0, 0.0, c.fy, c.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
    r2::encode_camera_info(cdr_, info);
    write(ch_camera_info_[i], t_ns);
  }
}

void McapRecorder::record(const TickRecord& rec, const LogRow& row) {
  if (closed_) return;
  const std::uint64_t t_ns = to_ns(rec.t_s);
  const r2::Time stamp = r2::time_from_ns(t_ns);
  if (first_ || rec.t_s >= next_static_s_) {
    write_static(t_ns);
    next_static_s_ = (first_ ? rec.t_s : next_static_s_) + 1.0;
    if (first_) log(t_ns, 20, "canefollow.safety", fmt::format("state {}", row.safety_state));
    first_ = false;
  }

  // The frames (REP 105: odom -> base_link from the wheels; map -> odom from the truth).
  tf_.clear();
  tf_.push_back(planar(stamp, "odom", "base_link", row.odom[0], row.odom[1], row.odom[2]));
  if (finite(row.est_phc))
    tf_.push_back(
        planar(stamp, "base_link", "person", row.est_phc[0], row.est_phc[1], row.est_phc[2]));
  if (finite(row.raw_left))
    tf_.push_back(
        planar(stamp, "base_link", "left_calf", row.raw_left[0], row.raw_left[1], row.raw_left[2]));
  if (finite(row.raw_right))
    tf_.push_back(planar(stamp, "base_link", "right_calf", row.raw_right[0], row.raw_right[1],
                         row.raw_right[2]));
  if (simulated_) {
    if (finite(row.robot_world) && finite(row.odom)) {
      // X_map_odom = X_map_body * X_odom_body^-1 (planar).
      const double th = row.robot_world[2] - row.odom[2];
      const double c = std::cos(th), s = std::sin(th);
      const double x = row.robot_world[0] - (c * row.odom[0] - s * row.odom[1]);
      const double y = row.robot_world[1] - (s * row.odom[0] + c * row.odom[1]);
      tf_.push_back(planar(stamp, "map", "odom", x, y, th));
    }
    if (finite(row.true_body))
      tf_.push_back(planar(stamp, "base_link", "true_body", row.true_body[0], row.true_body[1],
                           row.true_body[2]));
    if (finite(row.true_left))
      tf_.push_back(planar(stamp, "base_link", "true_left_calf", row.true_left[0], row.true_left[1],
                           row.true_left[2]));
    if (finite(row.true_right))
      tf_.push_back(planar(stamp, "base_link", "true_right_calf", row.true_right[0],
                           row.true_right[1], row.true_right[2]));
  }
  r2::encode_tf_message(cdr_, tf_);
  write(ch_tf_, t_ns);

  // The estimate.
  r2::encode_pose_stamped(cdr_, stamp, "base_link", {row.est_phc[0], row.est_phc[1], 0.0},
                          r2::quaternion_from_yaw(row.est_phc[2]));
  write(ch_pose_, t_ns);
  r2::encode_twist_stamped(cdr_, stamp, "base_link",
                           {row.person_vel_est[0], row.person_vel_est[1], 0.0},
                           {0.0, 0.0, row.person_vel_est[2]});
  write(ch_twist_, t_ns);
  if (simulated_ && finite(row.err)) {
    r2::encode_vector3_stamped(cdr_, stamp, "base_link", {row.err[0], row.err[1], row.err[2]});
    write(ch_error_, t_ns);
  }
  if (finite(row.est_phc)) {
    const Pose2 e = following_error({row.target[0], row.target[1], row.target[2]},
                                    {row.est_phc[0], row.est_phc[1], row.est_phc[2]});
    r2::encode_vector3_stamped(cdr_, stamp, "base_link", {e.x, e.y, e.theta});
    write(ch_error_self_, t_ns);
  }

  // Commands and measurements.
  r2::encode_twist_stamped(cdr_, stamp, "base_link", {row.cmd_body[0], row.cmd_body[1], 0.0},
                           {0.0, 0.0, row.cmd_body[2]});
  write(ch_cmd_body_, t_ns);
  r2::encode_joint_state(cdr_, stamp, "base_link", kWheelNames, {}, row.cmd_w, {});
  write(ch_wheels_cmd_, t_ns);
  r2::encode_joint_state(cdr_, stamp, "base_link", kWheelNames, {}, row.meas_w, {});
  write(ch_wheels_meas_, t_ns);
  r2::encode_wrench_stamped(cdr_, stamp, "base_link", {row.force[0], row.force[1], row.force[2]},
                            {0.0, 0.0, 0.0});
  write(ch_wrench_, t_ns);

  // Detections: clear the previous tick's, then one thin cube per (camera, tag) detection at
  // its kept pose; green if fusion used it, red if not.
  markers_.clear();
  r2::Marker clear;
  clear.stamp = stamp;
  clear.frame_id = "base_link";
  clear.ns = "tags";
  clear.action = 3;  // DELETEALL
  markers_.push_back(clear);
  const FusionOutput& fu = *rec.fusion;
  const double size = cfg_.tags.size_m;
  for (std::size_t k = 0; k < fu.detections.size(); ++k) {
    const DetectionRecord& d = fu.detections[k];
    r2::Marker m;
    m.stamp = stamp;
    m.frame_id = "base_link";
    m.ns = "tags";
    m.id = static_cast<std::int32_t>(k);
    m.type = 1;  // CUBE
    const Vec3 p = d.X_body_tag.translation();
    const Eigen::Quaterniond q(d.X_body_tag.linear());
    m.position = {p.x(), p.y(), p.z()};
    m.orientation = {q.x(), q.y(), q.z(), q.w()};
    m.scale = {size, size, 0.002};
    m.color =
        d.used ? r2::ColorRGBA{0.1F, 0.8F, 0.2F, 0.9F} : r2::ColorRGBA{0.9F, 0.2F, 0.1F, 0.9F};
    markers_.push_back(m);
  }
  r2::encode_marker_array(cdr_, markers_);
  write(ch_detections_, t_ns);

  // Events (rare: formatting allocates only then).
  if (rec.command != nullptr && rec.command->has_event) {
    const SafetyEvent& e = rec.command->event;
    // INFO for following and idle, WARN for stopping, stopped and the e-stop, ERROR for a
    // fault.
    const std::uint8_t level = e.to == SafetyState::kFault                                     ? 40
                               : e.to == SafetyState::kFollowing || e.to == SafetyState::kIdle ? 20
                                                                                               : 30;
    log(to_ns(e.t_s), level, "canefollow.safety",
        fmt::format("{} -> {}: {}", to_string(e.from), to_string(e.to), e.cause));
  }
  for (const CameraHealthEvent& e : rec.health_events) {
    const std::size_t i = static_cast<std::size_t>(e.camera);
    const std::string name = i < cfg_.cameras.size() ? cfg_.cameras[i].name : "?";
    log(to_ns(e.t_s), e.recovered ? 20 : 30, "canefollow.camera_health",
        fmt::format("camera {} ({}): {} {} after {:.2f} s", e.camera, name, to_string(e.kind),
                    e.recovered ? "recovered" : "raised", e.duration_s));
  }
}

void McapRecorder::close() {
  if (closed_) return;
  closed_ = true;
  writer_->close();
  file_.close();
  if (!writer_->ok() || file_.fail())
    throw std::runtime_error(fmt::format("cannot write {}: {}", path_.string(),
                                         std::strerror(errno != 0 ? errno : EIO)));
}

}  // namespace canefollow
