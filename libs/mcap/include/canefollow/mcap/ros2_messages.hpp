#pragma once
// ROS 2 messages as MCAP needs them: the CDR encoding (cdr.hpp) of the few message types a
// canefollow run records, and their `ros2msg` schema texts (the MCAP registry's ros2msg: the
// type's .msg definition, then every type it depends on, each after a line of 80 '=' and a
// line `MSG: pkg/Type`). The definitions are those of ROS 2 (Humble) with field types
// written fully qualified; visualization_msgs/Marker is the Foxy/Galactic definition (without
// the texture and mesh_file fields Humble added), which is what the schema text says.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "canefollow/mcap/cdr.hpp"

namespace canefollow::mcap::ros2 {

/// builtin_interfaces/Time (and Duration: the same fields).
struct Time {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
};
Time time_from_ns(std::uint64_t ns);

struct Vector3 {
  double x = 0.0, y = 0.0, z = 0.0;
};
struct Quaternion {
  double x = 0.0, y = 0.0, z = 0.0, w = 1.0;
};
/// A rotation about z by `yaw_rad` (planar poses).
Quaternion quaternion_from_yaw(double yaw_rad);

/// geometry_msgs/TransformStamped: `child_frame_id` in `frame_id` (X_frame_child).
struct TransformStamped {
  Time stamp;
  std::string_view frame_id, child_frame_id;
  Vector3 translation;
  Quaternion rotation;
};

struct ColorRGBA {
  float r = 0.0F, g = 0.0F, b = 0.0F, a = 1.0F;
};

/// visualization_msgs/Marker (points, colors: empty; mesh fields: empty).
struct Marker {
  Time stamp;
  std::string_view frame_id, ns;
  std::int32_t id = 0;
  std::int32_t type = 1;    // CUBE
  std::int32_t action = 0;  // ADD; 3: DELETEALL
  Vector3 position;
  Quaternion orientation;
  Vector3 scale{1.0, 1.0, 1.0};
  ColorRGBA color;
  Time lifetime;  // 0: forever
  bool frame_locked = false;
  std::string_view text;
};

/// sensor_msgs/CameraInfo.
struct CameraInfo {
  Time stamp;
  std::string_view frame_id;
  std::uint32_t height = 0, width = 0;
  std::string_view distortion_model;  // plumb_bob: d = [k1, k2, p1, p2, k3]
  std::span<const double> d;
  std::array<double, 9> k{}, r{};
  std::array<double, 12> p{};
};

/// rcl_interfaces/Log; levels DEBUG 10, INFO 20, WARN 30, ERROR 40, FATAL 50.
struct Log {
  Time stamp;
  std::uint8_t level = 20;
  std::string_view name, msg, file, function;
  std::uint32_t line = 0;
};

// Each encoder starts the writer anew (reset) and leaves one whole message in it.
void encode_tf_message(CdrWriter& w, std::span<const TransformStamped> transforms);
void encode_pose_stamped(CdrWriter& w, Time stamp, std::string_view frame_id,
                         const Vector3& position, const Quaternion& orientation);
void encode_twist_stamped(CdrWriter& w, Time stamp, std::string_view frame_id,
                          const Vector3& linear, const Vector3& angular);
void encode_wrench_stamped(CdrWriter& w, Time stamp, std::string_view frame_id,
                           const Vector3& force, const Vector3& torque);
void encode_vector3_stamped(CdrWriter& w, Time stamp, std::string_view frame_id, const Vector3& v);
/// sensor_msgs/JointState; position/velocity/effort may each be empty.
void encode_joint_state(CdrWriter& w, Time stamp, std::string_view frame_id,
                        std::span<const std::string_view> names, std::span<const double> position,
                        std::span<const double> velocity, std::span<const double> effort);
void encode_camera_info(CdrWriter& w, const CameraInfo& info);
void encode_marker_array(CdrWriter& w, std::span<const Marker> markers);
void encode_log(CdrWriter& w, const Log& log);

/// The ros2msg schema text of `type` ("pkg/msg/Type" or "pkg/Type"), one of the types above
/// (tf2_msgs/TFMessage, geometry_msgs/PoseStamped, TwistStamped, WrenchStamped,
/// Vector3Stamped, sensor_msgs/JointState, CameraInfo, visualization_msgs/MarkerArray,
/// rcl_interfaces/Log) or a type they depend on. Empty for an unknown type.
std::string ros2msg_schema(std::string_view type);

}  // namespace canefollow::mcap::ros2
