add_library(cf_seam INTERFACE)
add_library(canefollow::seam ALIAS cf_seam)
target_include_directories(cf_seam INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cf_seam INTERFACE canefollow::geometry canefollow::perception canefollow::protocol opencv_core)
