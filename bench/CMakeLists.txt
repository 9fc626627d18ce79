# Google Benchmark programs (not run by CTest; speed is measured here, never asserted in tests).
add_executable(perception_bench perception_bench.cpp)
target_compile_options(perception_bench PRIVATE ${CANEFOLLOW_WARNINGS})
target_compile_definitions(perception_bench PRIVATE
  CANEFOLLOW_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
target_link_libraries(perception_bench PRIVATE canefollow::perception apriltag::apriltag
  opencv_imgcodecs benchmark::benchmark)
