kobito_test(config_tests LABEL unit
  SOURCES reader_test.cpp regular_file_test.cpp tilt_test.cpp json_writer_test.cpp
          record_file_test.cpp toml_edit_test.cpp tracking_def_test.cpp synthetic_def_test.cpp
          window_def_test.cpp prop_drive_def_test.cpp visitor_def_test.cpp experiment_def_test.cpp
          world_def_test.cpp kobito_def_test.cpp scenarios_def_test.cpp installation_def_test.cpp
          durable_file_test.cpp board_def_test.cpp camera_calibration_def_test.cpp layout_def_test.cpp
          actuator_calibration_def_test.cpp display_calibration_def_test.cpp
          site_calibration_def_test.cpp
  LIBS kobito::config)
# fallback.hpp walks the default files with toml++ as the reader includes it (config/src/toml.hpp).
target_include_directories(config_tests PRIVATE ${PROJECT_SOURCE_DIR}/config/src ${TOMLPP_INCLUDE_DIR})

kobito_fuzz(reader_fuzz SOURCES reader_fuzz.cpp LIBS kobito::config CORPUS ${PROJECT_SOURCE_DIR}/config/default
  DICT ${PROJECT_SOURCE_DIR}/tests/fuzz/toml.dict)
