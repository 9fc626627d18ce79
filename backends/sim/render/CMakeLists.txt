# Image-mode renderer of the simulator (owned by perception).
cf_library(sim_render
  SOURCES src/render.cpp src/render_motion_blur.cpp src/render_camera_effects.cpp
  DEPS canefollow::perception canefollow::geometry canefollow::config opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs opencv_calib3d fmt::fmt)
cf_test(sim_render_test SOURCES test/render_test.cpp DEPS canefollow::sim_render)
cf_test(sim_render_tracking_test SOURCES test/tracking_windows_test.cpp DEPS canefollow::sim_render)
