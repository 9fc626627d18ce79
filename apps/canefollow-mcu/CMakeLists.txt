# canefollow-mcu: the firmware core on the host against simulated motors, on a serial device
# or a pty (docs/link.md).
add_executable(canefollow-mcu src/main.cpp)
target_compile_options(canefollow-mcu PRIVATE ${CANEFOLLOW_WARNINGS})
target_link_libraries(canefollow-mcu PRIVATE canefollow::firmware_host canefollow::serial CLI11::CLI11)

# End to end: SerialBase against a real canefollow-mcu child process over a pty.
cf_test(mcu_e2e_test SOURCES test/e2e_test.cpp DEPS canefollow::serial LABELS e2e)
target_compile_definitions(mcu_e2e_test PRIVATE CANEFOLLOW_MCU_BIN="$<TARGET_FILE:canefollow-mcu>")
add_dependencies(mcu_e2e_test canefollow-mcu)
