cf_library(fusion
  SOURCES src/tag_to_leg.cpp
  DEPS canefollow::geometry canefollow::config)
cf_test(fusion_tag_to_leg_test SOURCES test/tag_to_leg_test.cpp DEPS canefollow::fusion)
