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
