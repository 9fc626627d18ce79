cf_library(runtime SOURCES src/clock.cpp src/following_loop.cpp src/tick_aligner.cpp
  src/frame_detector.cpp
  DEPS canefollow::seam canefollow::config canefollow::perception canefollow::fusion
       canefollow::control canefollow::kinematics)
cf_test(runtime_tick_aligner_test SOURCES test/tick_aligner_test.cpp DEPS canefollow::runtime)
cf_test(runtime_following_loop_test SOURCES test/following_loop_test.cpp DEPS canefollow::runtime)
cf_test(runtime_loop_timing_test SOURCES test/loop_timing_test.cpp DEPS canefollow::runtime)
cf_test(runtime_command_source_test SOURCES test/command_source_test.cpp DEPS canefollow::runtime)
# The parameter table against the constructors (and the serial base's own checks).
cf_test(runtime_config_limits_test SOURCES test/config_limits_test.cpp
  DEPS canefollow::runtime canefollow::serial)
# The loop's test builds its detections with the fusion tests' helper (synthetic_tags.hpp).
target_include_directories(runtime_following_loop_test PRIVATE ${PROJECT_SOURCE_DIR}/libs/fusion/test)
target_include_directories(runtime_loop_timing_test PRIVATE ${PROJECT_SOURCE_DIR}/libs/fusion/test)
