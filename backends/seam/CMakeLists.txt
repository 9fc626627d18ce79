# The seam in two halves: the base (wheel commands out, status in; no OpenCV) and the cameras.
add_library(cf_seam_base INTERFACE)
add_library(canefollow::seam_base ALIAS cf_seam_base)
target_include_directories(cf_seam_base INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cf_seam_base INTERFACE canefollow::geometry canefollow::control
                      canefollow::protocol)
add_library(cf_seam INTERFACE)
add_library(canefollow::seam ALIAS cf_seam)
target_link_libraries(cf_seam INTERFACE canefollow::seam_base canefollow::perception opencv_core)
# Installed and exported as canefollow::seam_base and canefollow::seam (docs/install.md).
set_target_properties(cf_seam_base PROPERTIES EXPORT_NAME seam_base)
set_target_properties(cf_seam PROPERTIES EXPORT_NAME seam)
install(TARGETS cf_seam_base cf_seam EXPORT canefollowTargets COMPONENT dev)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
# The base half alone: compiles and links without OpenCV.
cf_test(seam_base_half_test SOURCES test/base_half_test.cpp DEPS canefollow::seam_base)
