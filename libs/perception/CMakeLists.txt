cf_library(perception
  SOURCES src/pose.cpp
  DEPS canefollow::geometry canefollow::config opencv_core opencv_calib3d)
cf_test(perception_pose_test SOURCES test/pose_test.cpp DEPS canefollow::perception)
