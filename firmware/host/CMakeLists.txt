cf_library(firmware_host SOURCES src/motor_plant.cpp DEPS canefollow::firmware)
