cf_library(config
  SOURCES src/default_config.cpp src/config_yaml.cpp
  DEPS canefollow::geometry yaml-cpp)
# The firmware's header only: the test checks base.command_timeout_ms against its cap.
cf_test(config_test SOURCES test/config_yaml_test.cpp DEPS canefollow::config canefollow::firmware)

# Prints describe_config_keys(): the key table of docs/configuration.md.
add_executable(cf_config_keys tools/config_keys.cpp)
target_compile_options(cf_config_keys PRIVATE ${CANEFOLLOW_WARNINGS})
target_link_libraries(cf_config_keys PRIVATE canefollow::config)
