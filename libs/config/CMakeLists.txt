cf_library(config
  SOURCES src/default_config.cpp src/config_yaml.cpp src/config_keys.cpp src/config_params.cpp
          src/config_params_cameras.cpp src/config_params_perception.cpp
          src/config_params_fusion.cpp src/config_params_control.cpp src/config_params_safety.cpp
          src/calibration_files.cpp src/calibration_loader.cpp src/calibration_param.cpp
  DEPS canefollow::geometry yaml-cpp)
# The firmware's header only: the test checks base.command_timeout_ms against its cap.
cf_test(config_test SOURCES test/config_yaml_test.cpp DEPS canefollow::config canefollow::firmware)
# cameras[].calibration: camera_info and Kalibr camchain files (docs/calibration.md).
cf_test(config_calibration_test SOURCES test/calibration_files_test.cpp DEPS canefollow::config)
# The table's machinery on a table of its own: includes the private headers of src/.
cf_test(config_table_test SOURCES test/config_table_test.cpp DEPS canefollow::config)
if(TARGET config_table_test)  # not in the fuzz build
  target_include_directories(config_table_test PRIVATE src)
endif()

# Prints describe_config_keys(): the key table of docs/configuration.md.
add_executable(cf_config_keys tools/config_keys.cpp)
target_compile_options(cf_config_keys PRIVATE ${CANEFOLLOW_WARNINGS})
target_link_libraries(cf_config_keys PRIVATE canefollow::config)
