# The simulated world: person, paths and scenarios, robot body, geometric cameras
# (spec/simulation.md). render/ (image mode) is added by its own engineer.
cf_library(sim
  SOURCES src/subject.cpp src/gait.cpp src/path.cpp src/scenario.cpp src/scenario_parse.cpp
          src/person.cpp src/person_pose.cpp src/ground.cpp src/geometric_cameras.cpp
          src/camera_outliers.cpp src/frame_schedule.cpp src/world.cpp src/world_deviation.cpp
          src/scenario_family.cpp src/scenario_family_fit.cpp src/transient_sets.cpp
  DEPS canefollow::geometry canefollow::config canefollow::seam canefollow::kinematics
       canefollow::perception canefollow::fusion
  PRIVATE_DEPS yaml-cpp fmt::fmt)
cf_test(sim_test
  SOURCES test/gait_test.cpp test/path_scenario_test.cpp test/cameras_test.cpp
          test/world_test.cpp test/frame_schedule_test.cpp test/world_deviation_test.cpp
          test/person_variability_test.cpp
          test/outliers_test.cpp test/scenario_family_test.cpp
          test/fusion_outliers_test.cpp
  DEPS canefollow::sim)
# The world's own speed (a plain program: bench/world_bench.cpp prints CPU time).
add_executable(sim_world_bench bench/world_bench.cpp)
target_compile_options(sim_world_bench PRIVATE ${CANEFOLLOW_WARNINGS})
target_compile_definitions(sim_world_bench PRIVATE CANEFOLLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(sim_world_bench PRIVATE canefollow::sim)
# The tuning set's sweep of the leg-consistency rules against the outliers (minutes; a program,
# not a test: its figures are docs/improved-method.md's). Shares the test's tally.
add_executable(sim_fusion_outlier_sweep bench/fusion_outlier_sweep.cpp)
target_compile_options(sim_fusion_outlier_sweep PRIVATE ${CANEFOLLOW_WARNINGS})
target_compile_definitions(sim_fusion_outlier_sweep PRIVATE
                           CANEFOLLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(sim_fusion_outlier_sweep PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
target_link_libraries(sim_fusion_outlier_sweep PRIVATE canefollow::sim)
