# canefollow-mcu: the firmware core on the host against simulated motors, on a serial device
# or a pty (docs/link.md).
add_executable(canefollow-mcu src/main.cpp)
target_compile_options(canefollow-mcu PRIVATE ${CANEFOLLOW_WARNINGS})
target_link_libraries(canefollow-mcu PRIVATE canefollow::firmware_host canefollow::serial CLI11::CLI11)

# End to end: SerialBase against a real canefollow-mcu child process over a pty.
# Every test that opens a pty holds the lock "pty": a serial base reconnecting by path after
# its peer died would open the next test's pty when the kernel reuses the number.
cf_test(mcu_e2e_test SOURCES test/e2e_test.cpp DEPS canefollow::serial LABELS e2e
        RESOURCE_LOCK pty)
target_compile_definitions(mcu_e2e_test PRIVATE CANEFOLLOW_MCU_BIN="$<TARGET_FILE:canefollow-mcu>")
add_dependencies(mcu_e2e_test canefollow-mcu)
