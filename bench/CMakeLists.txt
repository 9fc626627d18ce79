# Google Benchmark programs (not run by CTest; speed is measured here, never asserted in tests).
add_executable(perception_bench perception_bench.cpp)
target_compile_options(perception_bench PRIVATE ${CANEFOLLOW_WARNINGS})
target_compile_definitions(perception_bench PRIVATE
  CANEFOLLOW_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
target_link_libraries(perception_bench PRIVATE canefollow::perception apriltag::apriltag
  opencv_imgcodecs benchmark::benchmark)

if(TARGET cf_sim_render)
  add_executable(render_bench render_bench.cpp)
  target_compile_options(render_bench PRIVATE ${CANEFOLLOW_WARNINGS})
  target_link_libraries(render_bench PRIVATE canefollow::sim_render canefollow::perception
    benchmark::benchmark)
endif()

# Tracking detection against full-frame detection on rendered frames of a walk
# (docs/perception.md, "Tracking detection").
if(TARGET cf_sim_base)
  add_executable(tracking_bench tracking_bench.cpp)
  target_compile_options(tracking_bench PRIVATE ${CANEFOLLOW_WARNINGS})
  target_compile_definitions(tracking_bench PRIVATE CANEFOLLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(tracking_bench PRIVATE canefollow::sim_base canefollow::runtime
    benchmark::benchmark)
endif()
