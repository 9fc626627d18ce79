// The ros2msg schema texts: the definition first, then each dependency once after the
// separator (MCAP registry, ros2msg / ros1msg); decoding against them is checked by the
// independent reader in tools/mcap-check (CTest mcap_node_check).
#include "canefollow/mcap/ros2_messages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace canefollow::mcap::ros2 {
namespace {

const std::string kSep =
    "\n================================================================================\nMSG: ";

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST(Ros2Schema, TfMessageHasEachDependencyOnce) {
  const std::string s = ros2msg_schema("tf2_msgs/msg/TFMessage");
  EXPECT_EQ(s.rfind("geometry_msgs/TransformStamped[] transforms\n", 0), 0u);
  // TransformStamped -> Header -> Time, Transform -> Vector3, Quaternion: 6 types.
  EXPECT_EQ(count(s, kSep), 6u);
  for (const char* t :
       {"geometry_msgs/TransformStamped", "std_msgs/Header", "builtin_interfaces/Time",
        "geometry_msgs/Transform", "geometry_msgs/Vector3", "geometry_msgs/Quaternion"})
    EXPECT_EQ(count(s, kSep + t + "\n"), 1u) << t;
}

TEST(Ros2Schema, AcceptsBothNameForms) {
  EXPECT_EQ(ros2msg_schema("sensor_msgs/msg/CameraInfo"), ros2msg_schema("sensor_msgs/CameraInfo"));
  EXPECT_NE(ros2msg_schema("sensor_msgs/CameraInfo").find("MSG: sensor_msgs/RegionOfInterest\n"),
            std::string::npos);
  EXPECT_TRUE(ros2msg_schema("nope/msg/Nothing").empty());
}

TEST(Ros2Time, SplitsNanoseconds) {
  const Time t = time_from_ns(12'345'678'901ULL);
  EXPECT_EQ(t.sec, 12);
  EXPECT_EQ(t.nanosec, 345'678'901u);
}

TEST(Ros2Quaternion, YawAboutZ) {
  const Quaternion q = quaternion_from_yaw(M_PI / 2.0);  // 90 deg: (0, 0, sin 45, cos 45)
  EXPECT_NEAR(q.z, std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(q.w, std::sqrt(0.5), 1e-15);
  EXPECT_EQ(q.x, 0.0);
}

}  // namespace
}  // namespace canefollow::mcap::ros2
