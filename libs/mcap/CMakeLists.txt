# MCAP files (website/docs/spec of the MCAP project) with ROS 2 messages: CDR encoding and
# ros2msg schemas. Pure: writes to a std::ostream the caller gives it.
cf_library(mcap SOURCES src/mcap_writer.cpp src/cdr.cpp src/ros2_messages.cpp)
cf_test(mcap_test SOURCES test/mcap_writer_test.cpp test/cdr_test.cpp test/ros2_messages_test.cpp
  DEPS canefollow::mcap)
