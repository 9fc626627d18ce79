cf_library(kinematics SOURCES src/mecanum.cpp src/odometry.cpp DEPS Eigen3::Eigen canefollow::geometry PRIVATE_DEPS canefollow::config)
cf_test(kinematics_test SOURCES test/mecanum_test.cpp DEPS canefollow::kinematics canefollow::config)
