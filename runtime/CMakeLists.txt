cf_library(runtime SOURCES src/clock.cpp src/following_loop.cpp src/tick_aligner.cpp
  src/resident_memory.cpp
  src/frame_detector.cpp src/detect_pool.cpp
  DEPS canefollow::seam canefollow::config canefollow::perception canefollow::fusion
       canefollow::control canefollow::kinematics Threads::Threads)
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
# The detector pool on rendered frames (the image mode's renderer).
if(TARGET cf_sim_render)
  cf_test(runtime_detect_pool_test SOURCES test/detect_pool_test.cpp
    DEPS canefollow::runtime canefollow::sim_render)
endif()
