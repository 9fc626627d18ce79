cf_library(geometry SOURCES src/geometry.cpp DEPS Eigen3::Eigen)
cf_test(geometry_test SOURCES test/geometry_test.cpp DEPS canefollow::geometry)
