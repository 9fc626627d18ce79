# The serial protocol (spec/protocol.md): pure, no I/O, no heap; shared with the firmware.
cf_library(protocol SOURCES src/protocol.cpp)
cf_test(protocol_test SOURCES test/protocol_test.cpp DEPS canefollow::protocol)
