# A project outside canefollow that uses its installed libraries (packaging/test/install_test.sh
# builds it against an installed prefix with CMAKE_PREFIX_PATH; docs/install.md).
cmake_minimum_required(VERSION 3.25)
project(canefollow_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(canefollow 0.1 CONFIG REQUIRED)
# Every library of the package is there (docs/install.md lists them).
foreach(lib geometry kinematics protocol perception fusion control metrics mcap config firmware
        firmware_host seam_base seam serial capture sim sim_render sim_base runtime)
  if(NOT TARGET canefollow::${lib})
    message(FATAL_ERROR "find_package(canefollow): no target canefollow::${lib}")
  endif()
endforeach()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE canefollow::kinematics canefollow::protocol)
