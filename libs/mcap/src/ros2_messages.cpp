#include "canefollow/mcap/ros2_messages.hpp"

#include <cmath>
#include <sstream>
#include <utility>
#include <vector>

namespace canefollow::mcap::ros2 {
namespace {

// The .msg definitions (ROS 2 Humble's, field types fully qualified; see the header).
const std::pair<std::string_view, std::string_view> kDefinitions[] = {
    {"builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n"},
    {"builtin_interfaces/Duration", "int32 sec\nuint32 nanosec\n"},
    {"std_msgs/Header", "builtin_interfaces/Time stamp\nstring frame_id\n"},
    {"std_msgs/ColorRGBA", "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n"},
    {"geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"},
    {"geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n"},
    {"geometry_msgs/Quaternion", "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"},
    {"geometry_msgs/Pose", "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n"},
    {"geometry_msgs/PoseStamped", "std_msgs/Header header\ngeometry_msgs/Pose pose\n"},
    {"geometry_msgs/Twist", "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n"},
    {"geometry_msgs/TwistStamped", "std_msgs/Header header\ngeometry_msgs/Twist twist\n"},
    {"geometry_msgs/Wrench", "geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque\n"},
    {"geometry_msgs/WrenchStamped", "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n"},
    {"geometry_msgs/Vector3Stamped", "std_msgs/Header header\ngeometry_msgs/Vector3 vector\n"},
    {"geometry_msgs/Transform",
     "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n"},
    {"geometry_msgs/TransformStamped",
     "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n"},
    {"tf2_msgs/TFMessage", "geometry_msgs/TransformStamped[] transforms\n"},
    {"sensor_msgs/JointState",
     "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
     "float64[] effort\n"},
    {"sensor_msgs/RegionOfInterest",
     "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n"},
    {"sensor_msgs/CameraInfo",
     "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n"
     "float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\n"
     "uint32 binning_y\nsensor_msgs/RegionOfInterest roi\n"},
    {"visualization_msgs/Marker",
     "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\n"
     "int32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\n"
     "int32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\n"
     "int32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n"
     "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\n"
     "geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\n"
     "builtin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\n"
     "std_msgs/ColorRGBA[] colors\nstring text\nstring mesh_resource\n"
     "bool mesh_use_embedded_materials\n"},
    {"visualization_msgs/MarkerArray", "visualization_msgs/Marker[] markers\n"},
    {"rcl_interfaces/Log",
     "byte DEBUG=10\nbyte INFO=20\nbyte WARN=30\nbyte ERROR=40\nbyte FATAL=50\n"
     "builtin_interfaces/Time stamp\nuint8 level\nstring name\nstring msg\nstring file\n"
     "string function\nuint32 line\n"},
};

std::string_view definition(std::string_view type) {
  for (const auto& [name, def] : kDefinitions)
    if (name == type) return def;
  return {};
}

// "pkg/msg/Type" -> "pkg/Type".
std::string short_name(std::string_view type) {
  const std::size_t a = type.find("/msg/");
  if (a == std::string_view::npos) return std::string(type);
  return std::string(type.substr(0, a)) + "/" + std::string(type.substr(a + 5));
}

// Depth-first: each complex field type (a '/' in it) once, in the order first met.
void collect(std::string_view type, std::vector<std::string>& seen) {
  std::istringstream lines{std::string(definition(type))};
  std::string line;
  while (std::getline(lines, line)) {
    std::string field = line.substr(0, line.find(' '));
    field = field.substr(0, field.find('['));
    if (field.find('/') == std::string::npos) continue;
    bool known = false;
    for (const std::string& s : seen) known = known || s == field;
    if (known) continue;
    seen.push_back(field);
    collect(field, seen);
  }
}

void header(CdrWriter& w, Time stamp, std::string_view frame_id) {
  w.i32(stamp.sec);
  w.u32(stamp.nanosec);
  w.string(frame_id);
}
void vector3(CdrWriter& w, const Vector3& v) {
  w.f64(v.x);
  w.f64(v.y);
  w.f64(v.z);
}
void quaternion(CdrWriter& w, const Quaternion& q) {
  w.f64(q.x);
  w.f64(q.y);
  w.f64(q.z);
  w.f64(q.w);
}

}  // namespace

Time time_from_ns(std::uint64_t ns) {
  return {static_cast<std::int32_t>(ns / 1000000000u),
          static_cast<std::uint32_t>(ns % 1000000000u)};
}

Quaternion quaternion_from_yaw(double yaw_rad) {
  return {0.0, 0.0, std::sin(yaw_rad / 2.0), std::cos(yaw_rad / 2.0)};
}

void encode_tf_message(CdrWriter& w, std::span<const TransformStamped> transforms) {
  w.reset();
  w.sequence_size(transforms.size());
  for (const TransformStamped& t : transforms) {
    header(w, t.stamp, t.frame_id);
    w.string(t.child_frame_id);
    vector3(w, t.translation);
    quaternion(w, t.rotation);
  }
}

void encode_pose_stamped(CdrWriter& w, Time stamp, std::string_view frame_id,
                         const Vector3& position, const Quaternion& orientation) {
  w.reset();
  header(w, stamp, frame_id);
  vector3(w, position);
  quaternion(w, orientation);
}

void encode_twist_stamped(CdrWriter& w, Time stamp, std::string_view frame_id,
                          const Vector3& linear, const Vector3& angular) {
  w.reset();
  header(w, stamp, frame_id);
  vector3(w, linear);
  vector3(w, angular);
}

void encode_wrench_stamped(CdrWriter& w, Time stamp, std::string_view frame_id,
                           const Vector3& force, const Vector3& torque) {
  encode_twist_stamped(w, stamp, frame_id, force, torque);  // the same layout
}

void encode_vector3_stamped(CdrWriter& w, Time stamp, std::string_view frame_id, const Vector3& v) {
  w.reset();
  header(w, stamp, frame_id);
  vector3(w, v);
}

void encode_joint_state(CdrWriter& w, Time stamp, std::string_view frame_id,
                        std::span<const std::string_view> names, std::span<const double> position,
                        std::span<const double> velocity, std::span<const double> effort) {
  w.reset();
  header(w, stamp, frame_id);
  w.sequence_size(names.size());
  for (std::string_view n : names) w.string(n);
  w.f64s(position, true);
  w.f64s(velocity, true);
  w.f64s(effort, true);
}

void encode_camera_info(CdrWriter& w, const CameraInfo& c) {
  w.reset();
  header(w, c.stamp, c.frame_id);
  w.u32(c.height);
  w.u32(c.width);
  w.string(c.distortion_model);
  w.f64s(c.d, true);
  w.f64s(c.k, false);
  w.f64s(c.r, false);
  w.f64s(c.p, false);
  w.u32(0);                              // binning_x
  w.u32(0);                              // binning_y
  for (int i = 0; i < 4; ++i) w.u32(0);  // roi: the whole image
  w.boolean(false);
}

void encode_marker_array(CdrWriter& w, std::span<const Marker> markers) {
  w.reset();
  w.sequence_size(markers.size());
  for (const Marker& m : markers) {
    header(w, m.stamp, m.frame_id);
    w.string(m.ns);
    w.i32(m.id);
    w.i32(m.type);
    w.i32(m.action);
    vector3(w, m.position);
    quaternion(w, m.orientation);
    vector3(w, m.scale);
    w.f32(m.color.r);
    w.f32(m.color.g);
    w.f32(m.color.b);
    w.f32(m.color.a);
    w.i32(m.lifetime.sec);
    w.u32(m.lifetime.nanosec);
    w.boolean(m.frame_locked);
    w.sequence_size(0);  // points
    w.sequence_size(0);  // colors
    w.string(m.text);
    w.string("");  // mesh_resource
    w.boolean(false);
  }
}

void encode_log(CdrWriter& w, const Log& log) {
  w.reset();
  w.i32(log.stamp.sec);
  w.u32(log.stamp.nanosec);
  w.u8(log.level);
  w.string(log.name);
  w.string(log.msg);
  w.string(log.file);
  w.string(log.function);
  w.u32(log.line);
}

std::string ros2msg_schema(std::string_view type) {
  const std::string name = short_name(type);
  const std::string_view def = definition(name);
  if (def.empty()) return {};
  std::string text(def);
  std::vector<std::string> deps;
  collect(name, deps);
  for (const std::string& d : deps) {
    text += "\n================================================================================\n";
    text += "MSG: " + d + "\n";
    text += definition(d);
  }
  return text;
}

}  // namespace canefollow::mcap::ros2
