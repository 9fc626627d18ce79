cmake_minimum_required(VERSION 3.25)
project(canefollow VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(CANEFOLLOW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CANEFOLLOW_BENCHMARKS "Build the Google Benchmark programs" ON)
# The programs (apps/), their tests and the packaging; the sanitizer stage of scripts/test.sh
# builds without them: its tests are the libraries', backends' and loop's, and the programs'
# tests (end to end, slow) run in the release stage.
option(CANEFOLLOW_PROGRAMS "Build the programs of apps/ and the packaging" ON)
# The libFuzzer harnesses (fuzz/, docs/fuzzing.md): needs clang; builds only them and the
# libraries they need (preset `fuzz`), no tests or programs.
option(CANEFOLLOW_FUZZ "Build only the libFuzzer harnesses of fuzz/ (clang)" OFF)

# Warnings as errors for the project's own code only (third-party headers are SYSTEM).
set(CANEFOLLOW_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual -Wnull-dereference -Werror)
if(CANEFOLLOW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # GCC 12's flow warnings misfire inside libstdc++ when the sanitizers instrument an optimised
  # build (maybe-uninitialized in std::regex's std::function, a memset bound of 2^64 - 8 in
  # std::vector's fill); the release build keeps them as errors.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    list(APPEND CANEFOLLOW_WARNINGS -Wno-maybe-uninitialized -Wno-stringop-overflow
         -Wno-restrict -Wno-array-bounds)
  endif()
endif()
if(CANEFOLLOW_FUZZ)
  # Coverage instrumentation everywhere; the harnesses link libFuzzer (fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(apriltag REQUIRED)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
if(CANEFOLLOW_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

enable_testing()
include(GoogleTest)
include(GNUInstallDirs)

# cf_library(NAME SOURCES ... DEPS ...): a library of the project, headers under include/.
function(cf_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(cf_${name} ${ARG_SOURCES})
  add_library(canefollow::${name} ALIAS cf_${name})
  target_include_directories(cf_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(cf_${name} PRIVATE ${CANEFOLLOW_WARNINGS})
  target_link_libraries(cf_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  # Installed as canefollow::NAME of the exported package (packaging/CMakeLists.txt,
  # docs/install.md): libcanefollow_NAME.a and the headers of include/canefollow/.
  set_target_properties(cf_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME canefollow_${name})
  install(TARGETS cf_${name} EXPORT canefollowTargets COMPONENT dev
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/include)
    install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
  endif()
endfunction()

# cf_test(NAME SOURCES ... DEPS ... [LABELS ...] [RESOURCE_LOCK ...]): a GoogleTest program
# registered with CTest; tests sharing a RESOURCE_LOCK never run at the same time.
set(CANEFOLLOW_TEST_DEFINITIONS CANEFOLLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CANEFOLLOW_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
function(cf_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS;RESOURCE_LOCK" ${ARGN})
  if(CANEFOLLOW_FUZZ)
    return()  # the fuzz build has only the harnesses' smoke tests
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${CANEFOLLOW_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE ${CANEFOLLOW_TEST_DEFINITIONS})
  # Only the properties given: an empty value would shift the list (LABELS "RESOURCE_LOCK").
  if(ARG_LABELS AND ARG_RESOURCE_LOCK)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}"
                         RESOURCE_LOCK "${ARG_RESOURCE_LOCK}")
  elseif(ARG_LABELS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
  elseif(ARG_RESOURCE_LOCK)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES
                         RESOURCE_LOCK "${ARG_RESOURCE_LOCK}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

if(CANEFOLLOW_FUZZ)
  # The libraries the harnesses need, built only as their dependencies (no tests: cf_test).
  foreach(dir libs/geometry libs/kinematics libs/protocol libs/perception libs/fusion
          libs/config libs/control backends/seam backends/sim)
    add_subdirectory(${dir} EXCLUDE_FROM_ALL)
  endforeach()
  add_subdirectory(fuzz)
  return()
endif()

# Pure algorithm libraries: no I/O.
add_subdirectory(libs/geometry)
add_subdirectory(libs/kinematics)
add_subdirectory(libs/protocol)
add_subdirectory(libs/perception)
add_subdirectory(libs/fusion)
add_subdirectory(libs/control)
add_subdirectory(libs/metrics)
add_subdirectory(libs/mcap)
# Configuration (YAML in, validated structs out).
add_subdirectory(libs/config)
# Firmware core: portable, no heap, no exceptions.
add_subdirectory(firmware)
# Backends behind the one seam.
add_subdirectory(backends/seam)
add_subdirectory(backends/serial)
add_subdirectory(backends/capture)
add_subdirectory(backends/sim)
if(EXISTS ${PROJECT_SOURCE_DIR}/backends/sim/render/CMakeLists.txt)
  add_subdirectory(backends/sim/render)
endif()
add_subdirectory(backends/sim_base)
# The following loop, shared by the robot and the simulator.
add_subdirectory(runtime)
if(CANEFOLLOW_PROGRAMS)
  # Programs.
  add_subdirectory(apps/canefollow)
  add_subdirectory(apps/canefollow-mcu)
  # Install rules, the exported CMake package, the Debian packages (docs/install.md).
  add_subdirectory(packaging)
endif()
if(CANEFOLLOW_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The experiment analysis (Python, Debian's interpreter with numpy/scipy/statsmodels).
add_test(NAME analyze_experiment_py
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/test_analyze_experiment.py)
set_tests_properties(analyze_experiment_py PROPERTIES LABELS python TIMEOUT 300)

# One .clang-format for all C++ sources (scripts/check-format.sh; needs clang-format).
find_program(CANEFOLLOW_CLANG_FORMAT clang-format)
if(CANEFOLLOW_CLANG_FORMAT)
  add_test(NAME format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)
  set_tests_properties(format PROPERTIES LABELS format ENVIRONMENT
                                         "CLANG_FORMAT=${CANEFOLLOW_CLANG_FORMAT}")
endif()
