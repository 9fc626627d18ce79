cf_library(fusion
  SOURCES src/tag_to_leg.cpp src/butterworth.cpp
  DEPS canefollow::geometry canefollow::config)
cf_test(fusion_tag_to_leg_test SOURCES test/tag_to_leg_test.cpp DEPS canefollow::fusion)
cf_test(fusion_butterworth_test SOURCES test/butterworth_test.cpp DEPS canefollow::fusion)
