# The simulator's backends behind the seam: the simulated base (the firmware core in-process
# against simulated motors, stepping the world) and the image-mode cameras.
cf_library(sim_base SOURCES src/sim_base.cpp src/image_cameras.cpp
  DEPS canefollow::sim canefollow::sim_render canefollow::firmware_host canefollow::protocol
       canefollow::seam)
