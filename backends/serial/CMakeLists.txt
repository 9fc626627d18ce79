# The real base: the microcontroller over a Linux serial port (spec/protocol.md).
cf_library(serial SOURCES src/serial_port.cpp src/serial_base.cpp
           DEPS canefollow::seam_base canefollow::config canefollow::protocol)
# RESOURCE_LOCK pty: see apps/canefollow-mcu/CMakeLists.txt.
cf_test(serial_test SOURCES test/serial_test.cpp DEPS canefollow::serial RESOURCE_LOCK pty)
