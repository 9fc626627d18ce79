# The microcontroller's core (portable: no heap, no exceptions, no OS) and, in host/, the
# simulated motors that the simulator and canefollow-mcu run it against.
cf_library(firmware SOURCES src/core.cpp src/velocity_pi.cpp DEPS canefollow::protocol)
target_compile_options(cf_firmware PRIVATE -fno-exceptions)
add_subdirectory(host)
cf_test(firmware_test SOURCES test/firmware_test.cpp DEPS canefollow::firmware_host)
