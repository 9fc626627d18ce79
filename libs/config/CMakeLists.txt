cf_library(config SOURCES src/default_config.cpp DEPS canefollow::geometry)
