cf_library(control
  SOURCES src/pid.cpp
  DEPS canefollow::kinematics canefollow::config canefollow::geometry)
cf_test(control_test
  SOURCES test/pid_test.cpp
  DEPS canefollow::control)
