kobito_test(config_tests LABEL unit
  SOURCES reader_test.cpp regular_file_test.cpp defs_test.cpp tilt_test.cpp json_writer_test.cpp
          record_file_test.cpp toml_edit_test.cpp durable_file_test.cpp
  LIBS kobito::config)

kobito_fuzz(reader_fuzz SOURCES reader_fuzz.cpp LIBS kobito::config CORPUS ${PROJECT_SOURCE_DIR}/config/default
  DICT ${PROJECT_SOURCE_DIR}/tests/fuzz/toml.dict)
