cf_library(perception
  SOURCES src/pose.cpp src/detector.cpp src/tracking_detector.cpp
  DEPS canefollow::geometry canefollow::config opencv_core opencv_calib3d
  PRIVATE_DEPS apriltag::apriltag fmt::fmt)
cf_test(perception_pose_test SOURCES test/pose_test.cpp DEPS canefollow::perception)
cf_test(perception_detector_test SOURCES test/detector_test.cpp
  DEPS canefollow::perception opencv_imgcodecs)
cf_test(perception_tracking_detector_test SOURCES test/tracking_detector_test.cpp
  DEPS canefollow::perception)
