cf_library(runtime SOURCES src/clock.cpp src/following_loop.cpp
  DEPS canefollow::seam canefollow::config canefollow::perception canefollow::fusion
       canefollow::control canefollow::kinematics)
