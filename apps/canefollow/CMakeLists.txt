# The `canefollow` program: wires the libraries and backends (spec/interfaces.md).
# The readers of `replay` (pure, standard library only: the fuzz harness compiles them alone).
add_library(cf_replay_io STATIC replay_io.cpp)
target_compile_options(cf_replay_io PRIVATE ${CANEFOLLOW_WARNINGS})
target_include_directories(cf_replay_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
add_library(cf_app STATIC sim_trial.cpp trial_output.cpp detect_command.cpp sim_command.cpp
  experiment_command.cpp run_command.cpp replay_command.cpp mcap_recorder.cpp
  paper_calibration.cpp cameras_command.cpp calibrate_command.cpp calibration_boards.cpp
  camera_info_output.cpp)
target_compile_options(cf_app PRIVATE ${CANEFOLLOW_WARNINGS})
target_include_directories(cf_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(cf_app PRIVATE CANEFOLLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The installed data (scenarios/, tools/, config/: packaging/CMakeLists.txt) relative to the
# installed program, so that an installed tree finds it wherever it is unpacked (data_dir.hpp).
target_sources(cf_app PRIVATE data_dir.cpp)
file(RELATIVE_PATH CANEFOLLOW_DATA_REL ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/canefollow)
set_property(SOURCE data_dir.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             CANEFOLLOW_DATA_REL="${CANEFOLLOW_DATA_REL}")
target_link_libraries(cf_app PUBLIC cf_replay_io canefollow::runtime canefollow::sim canefollow::sim_base
  canefollow::serial canefollow::capture canefollow::metrics canefollow::config canefollow::perception canefollow::mcap
  opencv_imgcodecs opencv_aruco CLI11::CLI11 fmt::fmt yaml-cpp Threads::Threads)
# `experiment`: its trials (and their `sim` command lines, --plan), results.csv from the trials'
# summary.json (--collect; nlohmann-json, Debian nlohmann-json3-dev).
find_package(nlohmann_json 3 REQUIRED)
target_sources(cf_app PRIVATE experiment_plan.cpp experiment_results.cpp)
target_link_libraries(cf_app PUBLIC nlohmann_json::nlohmann_json)
# One simulated trial (sim_trial.cpp) and its parts: the world behind the seam, the scoring,
# the velocity bench, the summary (summary.json with nlohmann-json, and the printed table).
target_sources(cf_app PRIVATE sim_adapters.cpp trial_scoring.cpp bench_velocity.cpp
  summary_json.cpp summary_table.cpp timing_summary.cpp run_summary.cpp)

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
# Camera health events and "never acquired" in the program's outputs (a dead camera).
cf_test(apps_health_test SOURCES test/health_test.cpp DEPS cf_app LABELS e2e)
target_compile_definitions(apps_health_test PRIVATE CANEFOLLOW_BIN="$<TARGET_FILE:canefollow>"
  CANEFOLLOW_TEST_TMP="${CANEFOLLOW_E2E_TMP}")
add_dependencies(apps_health_test canefollow)
# The fault-injection matrix (docs/scenarios.md's fault events): `canefollow sim` on scenarios
# the test writes, one row per fault, each checked for its safe state and timing.
cf_test(apps_fault_test SOURCES test/fault_matrix_test.cpp DEPS cf_app LABELS e2e)
target_compile_definitions(apps_fault_test PRIVATE CANEFOLLOW_BIN="$<TARGET_FILE:canefollow>"
  CANEFOLLOW_TEST_TMP="${CANEFOLLOW_E2E_TMP}")
add_dependencies(apps_fault_test canefollow)
# The program's inputs and outputs under damage and failure: replay, failed writes, SIGHUP.
cf_test(apps_io_e2e_test SOURCES test/io_e2e_test.cpp DEPS cf_app LABELS e2e)
target_compile_definitions(apps_io_e2e_test PRIVATE CANEFOLLOW_BIN="$<TARGET_FILE:canefollow>"
  CANEFOLLOW_TEST_TMP="${CANEFOLLOW_E2E_TMP}")
add_dependencies(apps_io_e2e_test canefollow)
# Unit tests of the program's parts without running it: the replay readers, the output writer.
cf_test(apps_unit_test SOURCES test/replay_io_test.cpp test/trial_output_test.cpp
  test/paper_calibration_test.cpp test/experiment_plan_test.cpp test/trial_parts_test.cpp
  test/end_at_rest_test.cpp DEPS cf_app)
target_compile_definitions(apps_unit_test PRIVATE CANEFOLLOW_TEST_TMP="${CANEFOLLOW_E2E_TMP}")
# `canefollow calibrate` on rendered ChArUco and floor tag board views with known truth
# (docs/calibration.md): intrinsics within 0.5 %, mounts within 5 mm / 0.5 deg.
cf_test(apps_calibrate_test SOURCES test/calibrate_test.cpp DEPS cf_app)
target_compile_definitions(apps_calibrate_test PRIVATE CANEFOLLOW_BIN="$<TARGET_FILE:canefollow>"
  CANEFOLLOW_TEST_TMP="${CANEFOLLOW_E2E_TMP}")
add_dependencies(apps_calibrate_test canefollow)
# The ideal world reproduces itself; calibration errors reach the world, the tape the robot.
cf_test(apps_world_test SOURCES test/world_test.cpp DEPS cf_app)
target_compile_definitions(apps_world_test PRIVATE CANEFOLLOW_TEST_TMP="${CANEFOLLOW_E2E_TMP}")
# `experiment transients` (docs/transients.md) on a tiny subset: its rows, columns and tables.
cf_test(apps_transients_test SOURCES test/transients_test.cpp DEPS cf_app LABELS e2e)
target_compile_definitions(apps_transients_test PRIVATE CANEFOLLOW_BIN="$<TARGET_FILE:canefollow>"
  CANEFOLLOW_TEST_TMP="${CANEFOLLOW_E2E_TMP}")
add_dependencies(apps_transients_test canefollow)
cf_test(apps_image_test SOURCES test/image_mode_test.cpp DEPS cf_app LABELS slow)
# Tracking detection against full-frame detection in two 3 s image-mode trials.
cf_test(apps_tracking_trial_test SOURCES test/tracking_trial_test.cpp DEPS cf_app LABELS slow)
target_compile_definitions(apps_image_test PRIVATE CANEFOLLOW_TEST_TMP="${CANEFOLLOW_E2E_TMP}")
# The simulated trial with its wheels driven over the serial link by canefollow-mcu (real time).
# RESOURCE_LOCK pty: see apps/canefollow-mcu/CMakeLists.txt.
cf_test(apps_serial_trial_test SOURCES test/serial_trial_test.cpp DEPS cf_app LABELS e2e
        RESOURCE_LOCK pty)
target_compile_definitions(apps_serial_trial_test PRIVATE CANEFOLLOW_BIN="$<TARGET_FILE:canefollow>"
  CANEFOLLOW_MCU_BIN="$<TARGET_FILE:canefollow-mcu>" CANEFOLLOW_TEST_TMP="${CANEFOLLOW_E2E_TMP}")
add_dependencies(apps_serial_trial_test canefollow canefollow-mcu)
# The serial trial spawns canefollow-mcu with the MCU tests' helper (mcu_process.hpp).
target_include_directories(apps_serial_trial_test PRIVATE ${PROJECT_SOURCE_DIR}/apps/canefollow-mcu/test)
# `canefollow run --frames` on frames recorded by an image-mode trial, canefollow-mcu --pty as
# the microcontroller (docs/capture.md); `canefollow cameras` on a machine without cameras.
add_test(NAME run_frames_e2e COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/run_frames_test.sh
  $<TARGET_FILE:canefollow> $<TARGET_FILE:canefollow-mcu> ${CANEFOLLOW_E2E_TMP}/run_frames)
# These runs are real time on the steady clock: they run alone (RUN_SERIAL), as a robot's
# computer would, so that a test beside them on a 2-core machine does not starve the loop
# (a run_faults_drops under load once never acquired the user before the fault's window).
set_tests_properties(run_frames_e2e PROPERTIES LABELS "e2e;slow" RESOURCE_LOCK pty RUN_SERIAL TRUE
  TIMEOUT 600)
# ... on faulty copies of one image-mode recording (dropped frames, frozen cameras, one or
# every camera unplugged mid-run; docs/capture.md, "Faulty recordings"): run_faults_record
# records it and makes the copies (cf_fault_recording), each other test plays one.
set(CANEFOLLOW_RUN_FAULTS bash ${CMAKE_CURRENT_SOURCE_DIR}/test/run_faults_test.sh)
add_test(NAME run_faults_record COMMAND ${CANEFOLLOW_RUN_FAULTS} record $<TARGET_FILE:canefollow>
  $<TARGET_FILE:canefollow-mcu> $<TARGET_FILE:cf_fault_recording> ${CANEFOLLOW_E2E_TMP}/run_faults)
set_tests_properties(run_faults_record PROPERTIES LABELS e2e FIXTURES_SETUP run_faults TIMEOUT 300)
foreach(fault drops frozen-same frozen-new unplug-one unplug-all)
  add_test(NAME run_faults_${fault} COMMAND ${CANEFOLLOW_RUN_FAULTS} ${fault}
    $<TARGET_FILE:canefollow> $<TARGET_FILE:canefollow-mcu> $<TARGET_FILE:cf_fault_recording>
    ${CANEFOLLOW_E2E_TMP}/run_faults)
  set_tests_properties(run_faults_${fault} PROPERTIES LABELS e2e RESOURCE_LOCK pty RUN_SERIAL TRUE
    FIXTURES_REQUIRED run_faults TIMEOUT 120)
endforeach()
# `experiment --plan` run by GNU parallel and `--collect`ed against the in-process experiment
# (exp1 and exp2 cut short; docs/experiments.md): the same results.csv but for realtime_factor.
add_test(NAME experiment_plan_parallel COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/plan_parallel_test.sh
  $<TARGET_FILE:canefollow> ${CANEFOLLOW_E2E_TMP}/plan_parallel)
set_tests_properties(experiment_plan_parallel PROPERTIES LABELS "e2e;slow" TIMEOUT 600)
add_test(NAME cameras_none COMMAND sh -c
  "if [ -d /dev/v4l/by-id ]; then exit 77; fi; '$<TARGET_FILE:canefollow>' cameras | grep -qx 'no cameras found (/dev/v4l/by-id has no video devices)'")
set_tests_properties(cameras_none PROPERTIES LABELS "e2e" SKIP_RETURN_CODE 77)
# run.mcap read back by independent readers (tools/mcap-check: @mcap/core and
# @foxglove/rosmsg2-serialization under Node.js, installed by scripts/setup.sh; docs/mcap.md):
# a 5 s trial writes it, the checker reads every record and decodes every message (and finds
# every topic and field the Foxglove layout plots), and damaged copies are refused.
# `--no-mcap` writes none.
find_program(CANEFOLLOW_NODE node)
if(NOT CANEFOLLOW_NODE)
  set(CANEFOLLOW_NODE node)  # the tests then fail, saying so: scripts/setup.sh installs it
endif()
set(CANEFOLLOW_MCAP_DIR ${CANEFOLLOW_E2E_TMP}/mcap)
set(CANEFOLLOW_MCAP_CHECK ${PROJECT_SOURCE_DIR}/tools/mcap-check)
add_test(NAME mcap_sim_trial COMMAND canefollow sim --scenario paper-path --duration 5 --quiet
  --no-figures --out ${CANEFOLLOW_MCAP_DIR}/trial)
set_tests_properties(mcap_sim_trial PROPERTIES FIXTURES_SETUP mcap_trial LABELS "e2e;node")
add_test(NAME mcap_node_check COMMAND ${CANEFOLLOW_NODE} ${CANEFOLLOW_MCAP_CHECK}/check.js
  ${CANEFOLLOW_MCAP_DIR}/trial/run.mcap --sim --min-messages 5000
  --layout ${PROJECT_SOURCE_DIR}/tools/foxglove/canefollow-layout.json)
add_test(NAME mcap_node_corrupt COMMAND ${CANEFOLLOW_NODE} ${CANEFOLLOW_MCAP_CHECK}/corrupt_test.js
  ${CANEFOLLOW_MCAP_DIR}/trial/run.mcap --sim)
set_tests_properties(mcap_node_check mcap_node_corrupt PROPERTIES FIXTURES_REQUIRED mcap_trial
  LABELS "e2e;node")
add_test(NAME mcap_no_mcap_flag COMMAND sh -c
  "rm -rf '${CANEFOLLOW_MCAP_DIR}/off' && '$<TARGET_FILE:canefollow>' sim --duration 1 --quiet --no-figures --no-mcap --out '${CANEFOLLOW_MCAP_DIR}/off' >/dev/null && test -f '${CANEFOLLOW_MCAP_DIR}/off/log.csv' && test ! -e '${CANEFOLLOW_MCAP_DIR}/off/run.mcap'")
# A run.mcap that cannot be written (a full disk): exit 1 naming it, the other files kept.
add_test(NAME mcap_full_disk COMMAND sh -c
  "d='${CANEFOLLOW_MCAP_DIR}/full' && rm -rf \"$d\" && mkdir -p \"$d\" && ln -s /dev/full \"$d/run.mcap\" && ! '$<TARGET_FILE:canefollow>' sim --duration 1 --quiet --no-figures --out \"$d\" 2>\"$d.err\" >/dev/null && grep -q 'cannot write .*run.mcap: No space left on device' \"$d.err\" && test -f \"$d/summary.json\"")
# `experiment`: no run.mcap by default (--keep-logs alone), one per trial with --mcap.
add_test(NAME mcap_experiment_flag COMMAND sh -c
  "d='${CANEFOLLOW_MCAP_DIR}/exp' && rm -rf \"$d--keep-logs\" \"$d--mcap\" && for f in --keep-logs --mcap; do '$<TARGET_FILE:canefollow>' experiment exp1 $f --trials 1 --duration 0.5 --methods improved --no-figures --quiet --out \"$d$f\" >/dev/null || exit 1; done && test $(find \"$d--keep-logs\" -name log.csv | wc -l) -eq 12 && test $(find \"$d--keep-logs\" -name run.mcap | wc -l) -eq 0 && test $(find \"$d--mcap\" -name run.mcap | wc -l) -eq 12")
set_tests_properties(mcap_no_mcap_flag mcap_full_disk mcap_experiment_flag PROPERTIES LABELS "e2e")
