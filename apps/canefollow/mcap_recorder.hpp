#pragma once
// run.mcap of a trial or a robot run (docs/mcap.md): the loop's ticks as ROS 2 messages (CDR,
// ros2msg schemas) beside the CSV files, for Foxglove, Rerun and the ROS 2 tools. Topics:
//
//   /tf                tf2_msgs/TFMessage   odom->base_link (wheel odometry), base_link->person
//                      (estimate), base_link->left_calf/right_calf (raw leg fixes); in
//                      simulation also map->odom (so that map->base_link is the true robot
//                      pose) and base_link->true_body, true_left_calf, true_right_calf
//   /tf_static         tf2_msgs/TFMessage   base_link->CAM_optical per camera, base_link->target
//   /CAM/camera_info   sensor_msgs/CameraInfo (plumb_bob from the camera's config), each second
//   /person/pose       geometry_msgs/PoseStamped   the estimate the controller used
//   /person/twist      geometry_msgs/TwistStamped  its rate in the body frame
//   /tracking/error    geometry_msgs/Vector3Stamped  target - true body (x, y m; z = theta
//                      rad), simulation only; /tracking/error_self: against the estimate
//   /base/cmd_body     geometry_msgs/TwistStamped  the commanded body twist
//   /wheels/command, /wheels/measured  sensor_msgs/JointState  wheel speeds (velocity, rad/s)
//   /handle/wrench     geometry_msgs/WrenchStamped the handle force (N)
//   /detections        visualization_msgs/MarkerArray  one cube per tag detection
//   /rosout            rcl_interfaces/Log  safety state changes and camera health events
//
// Log times are the loop's time t_s in nanoseconds (simulation: since the trial's start).
// Per tick nothing allocates once the buffers have grown; a failed write is reported by
// close().
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/mcap/cdr.hpp"
#include "canefollow/mcap/mcap_writer.hpp"
#include "canefollow/mcap/ros2_messages.hpp"

namespace canefollow {

struct TickRecord;
struct LogRow;

class McapRecorder {
 public:
  /// Creates `path`; throws std::runtime_error ("cannot write PATH: ERROR") when it cannot.
  /// `simulated`: publish the truth columns of the rows (map->odom, true_body, the error).
  McapRecorder(const std::filesystem::path& path, const Config& cfg, bool simulated);
  ~McapRecorder();
  McapRecorder(const McapRecorder&) = delete;
  McapRecorder& operator=(const McapRecorder&) = delete;

  /// One tick: `row` is its log.csv row (the truth columns NaN on the robot). Never throws.
  void record(const TickRecord& rec, const LogRow& row);
  /// Writes the summary and closes the file; throws std::runtime_error naming the file when
  /// any write failed. Further calls do nothing.
  void close();

 private:
  void write(std::uint16_t channel, std::uint64_t t_ns);
  void write_static(std::uint64_t t_ns);
  void log(std::uint64_t t_ns, std::uint8_t level, const char* name, const std::string& msg);

  std::filesystem::path path_;
  Config cfg_;
  bool simulated_;
  std::vector<char> file_buffer_;  // the stream's buffer (1 MiB): before file_, outlives it
  std::ofstream file_;
  std::unique_ptr<mcap::Writer> writer_;
  mcap::CdrWriter cdr_;
  std::vector<mcap::ros2::TransformStamped> tf_;
  std::vector<mcap::ros2::Marker> markers_;
  std::vector<std::string> optical_frames_;
  std::uint16_t ch_tf_ = 0, ch_tf_static_ = 0, ch_pose_ = 0, ch_twist_ = 0, ch_error_ = 0,
                ch_error_self_ = 0, ch_cmd_body_ = 0, ch_wheels_cmd_ = 0, ch_wheels_meas_ = 0,
                ch_wrench_ = 0, ch_detections_ = 0, ch_log_ = 0;
  std::vector<std::uint16_t> ch_camera_info_;
  double next_static_s_ = 0.0;
  bool first_ = true;
  bool closed_ = false;
};

}  // namespace canefollow
