# libFuzzer harnesses (docs/fuzzing.md): one program per input the project reads from outside,
# built by the `fuzz` preset only (CANEFOLLOW_FUZZ, clang). Each has its seed corpus in
# corpus/<name>/ (and maybe a dictionary <name>.dict) and a smoke run in CTest (label fuzz).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CANEFOLLOW_FUZZ needs clang (libFuzzer): use the `fuzz` preset")
endif()

# Executions of each smoke run. A count, not a time cap: with a fixed seed the same inputs run
# on every machine, however loaded, so a smoke run cannot pass here and fail in CI by speed.
set(CANEFOLLOW_FUZZ_SMOKE_RUNS 10000 CACHE STRING "libFuzzer -runs of each smoke test")

# cf_fuzzer(NAME SOURCES ... DEPS ...): a harness `fuzz_<NAME>` and its smoke test.
function(cf_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  set(target fuzz_${name})
  add_executable(${target} ${ARG_SOURCES})
  target_compile_options(${target} PRIVATE ${CANEFOLLOW_WARNINGS})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target} PRIVATE ${ARG_DEPS})
  # The smoke run writes what it finds to a scratch corpus (the first directory), never to
  # the seeds in the repository; a fixed seed makes it repeatable.
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  set(artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
  file(MAKE_DIRECTORY ${artifacts})
  set(dict_arg)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.dict)
    set(dict_arg -dict=${CMAKE_CURRENT_SOURCE_DIR}/${name}.dict)
  endif()
  # The scratch corpus is emptied first, so each smoke run starts from the seeds alone.
  add_test(NAME fuzz_${name}_smoke
           COMMAND sh -c "rm -rf \"$1\" && mkdir -p \"$1\" && shift && exec \"$@\"" sh
                   ${scratch} $<TARGET_FILE:${target}> -seed=1 -runs=${CANEFOLLOW_FUZZ_SMOKE_RUNS}
                   -print_final_stats=1
                   -artifact_prefix=${artifacts}/${name}- ${dict_arg} ${scratch}
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(fuzz_${name}_smoke PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

cf_fuzzer(protocol_stream SOURCES protocol_stream_fuzzer.cpp DEPS canefollow::protocol)
cf_fuzzer(config SOURCES config_fuzzer.cpp DEPS canefollow::config)
cf_fuzzer(scenario SOURCES scenario_fuzzer.cpp DEPS canefollow::sim)
# The replay readers: replay_io.cpp alone (standard library only), not the whole program.
set(replay_io ${PROJECT_SOURCE_DIR}/apps/canefollow/replay_io.cpp)
cf_fuzzer(replay_log SOURCES replay_fuzzer.cpp ${replay_io})
cf_fuzzer(replay_detections SOURCES replay_fuzzer.cpp ${replay_io})
target_compile_definitions(fuzz_replay_detections PRIVATE CANEFOLLOW_FUZZ_DETECTIONS)
foreach(t fuzz_replay_log fuzz_replay_detections)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/apps/canefollow)
endforeach()
