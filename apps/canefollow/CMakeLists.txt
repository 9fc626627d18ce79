# The `canefollow` program: wires the libraries and backends (spec/interfaces.md).
add_library(cf_app STATIC sim_trial.cpp trial_output.cpp detect_command.cpp sim_command.cpp
  experiment_command.cpp run_command.cpp replay_command.cpp)
target_compile_options(cf_app PRIVATE ${CANEFOLLOW_WARNINGS})
target_include_directories(cf_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(cf_app PRIVATE CANEFOLLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(cf_app PUBLIC canefollow::runtime canefollow::sim canefollow::sim_base
  canefollow::serial canefollow::metrics canefollow::config canefollow::perception
  opencv_imgcodecs opencv_videoio CLI11::CLI11 fmt::fmt yaml-cpp Threads::Threads)

add_executable(canefollow main.cpp)
target_compile_options(canefollow PRIVATE ${CANEFOLLOW_WARNINGS})
target_link_libraries(canefollow PRIVATE cf_app)

# End-to-end tests of the program (apps/canefollow/test): the command line, the output folder,
# safety in the loop, the improved method's claim; image mode against geometric is "slow".
set(CANEFOLLOW_E2E_TMP ${CMAKE_CURRENT_BINARY_DIR}/e2e_tmp)
cf_test(apps_e2e_test
  SOURCES test/cli_test.cpp test/outputs_test.cpp test/safety_test.cpp test/claim_test.cpp
  DEPS cf_app LABELS e2e)
target_compile_definitions(apps_e2e_test PRIVATE CANEFOLLOW_BIN="$<TARGET_FILE:canefollow>"
  CANEFOLLOW_TEST_TMP="${CANEFOLLOW_E2E_TMP}")
add_dependencies(apps_e2e_test canefollow)
cf_test(apps_image_test SOURCES test/image_mode_test.cpp DEPS cf_app LABELS slow)
target_compile_definitions(apps_image_test PRIVATE CANEFOLLOW_TEST_TMP="${CANEFOLLOW_E2E_TMP}")
# The simulated trial with its wheels driven over the serial link by canefollow-mcu (real time).
cf_test(apps_serial_trial_test SOURCES test/serial_trial_test.cpp DEPS cf_app LABELS e2e)
target_compile_definitions(apps_serial_trial_test PRIVATE CANEFOLLOW_BIN="$<TARGET_FILE:canefollow>"
  CANEFOLLOW_MCU_BIN="$<TARGET_FILE:canefollow-mcu>" CANEFOLLOW_TEST_TMP="${CANEFOLLOW_E2E_TMP}")
add_dependencies(apps_serial_trial_test canefollow canefollow-mcu)
# The serial trial spawns canefollow-mcu with the MCU tests' helper (mcu_process.hpp).
target_include_directories(apps_serial_trial_test PRIVATE ${PROJECT_SOURCE_DIR}/apps/canefollow-mcu/test)
