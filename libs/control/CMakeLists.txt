cf_library(control
  SOURCES src/pid.cpp src/following_controller.cpp src/command_limiter.cpp src/safety_supervisor.cpp src/command_pipeline.cpp
  DEPS canefollow::kinematics canefollow::config canefollow::geometry)
cf_test(control_test
  SOURCES test/pid_test.cpp test/following_controller_test.cpp test/command_limiter_test.cpp test/safety_supervisor_test.cpp test/command_pipeline_test.cpp
  DEPS canefollow::control)
