# toml++ is used header-only (Debian also ships a library built with exceptions, which we avoid).
find_path(TOMLPP_INCLUDE_DIR toml++/toml.h REQUIRED)
pkg_check_modules(GLM REQUIRED IMPORTED_TARGET glm)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)

kobito_module(config SOURCES
  src/reader.cpp
  src/json_writer.cpp
  src/regular_file.cpp
  src/durable_file.cpp
  src/record_file.cpp
  src/toml_edit.cpp
  src/data_dir.cpp
  src/installation_def.cpp
  src/world_def.cpp
  src/kobito_def.cpp
  src/scenarios_def.cpp
  src/tracking_def.cpp
  src/board_def.cpp
  src/camera_calibration_def.cpp
  src/layout_def.cpp
  src/actuator_calibration_def.cpp
  src/display_calibration_def.cpp
  src/site_calibration_def.cpp
  src/synthetic_def.cpp
  src/window_def.cpp
  src/prop_drive_def.cpp
  src/visitor_def.cpp
  src/experiment_def.cpp
  src/tilt.cpp
  src/stage_transform.cpp)
target_link_libraries(kobito_config PUBLIC PkgConfig::GLM fmt::fmt nlohmann_json::nlohmann_json)
target_include_directories(kobito_config PRIVATE ${TOMLPP_INCLUDE_DIR})
target_compile_definitions(kobito_config PRIVATE KOBITO_DEFAULT_DATA_DIR="${KOBITO_DEFAULT_DATA_DIR}")
