cf_library(fusion
  SOURCES src/tag_to_leg.cpp src/butterworth.cpp src/types.cpp src/occlusion.cpp
          src/leg_kalman.cpp src/joint_solve.cpp src/leg_fusion.cpp src/leg_fusion_fix.cpp
          src/person_tracker.cpp src/camera_health.cpp src/person_estimate.cpp
  DEPS canefollow::geometry canefollow::config canefollow::perception canefollow::kinematics)
cf_test(fusion_tag_to_leg_test SOURCES test/tag_to_leg_test.cpp DEPS canefollow::fusion)
cf_test(fusion_butterworth_test SOURCES test/butterworth_test.cpp DEPS canefollow::fusion)
cf_test(fusion_occlusion_test SOURCES test/occlusion_test.cpp DEPS canefollow::fusion)
cf_test(fusion_leg_fusion_test SOURCES test/leg_fusion_test.cpp DEPS canefollow::fusion)
cf_test(fusion_leg_consistency_test SOURCES test/leg_consistency_test.cpp DEPS canefollow::fusion)
cf_test(fusion_person_tracker_test SOURCES test/person_tracker_test.cpp DEPS canefollow::fusion)
cf_test(fusion_camera_health_test SOURCES test/camera_health_test.cpp DEPS canefollow::fusion)
cf_test(fusion_joint_solve_test SOURCES test/joint_solve_test.cpp DEPS canefollow::fusion)
cf_test(fusion_person_estimate_test SOURCES test/person_estimate_test.cpp DEPS canefollow::fusion)
