cf_library(kinematics SOURCES src/mecanum.cpp DEPS Eigen3::Eigen PRIVATE_DEPS canefollow::config)
cf_test(kinematics_test SOURCES test/mecanum_test.cpp DEPS canefollow::kinematics canefollow::config)
