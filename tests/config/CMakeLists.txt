kobito_test(config_tests LABEL unit
  SOURCES reader_test.cpp defs_test.cpp tilt_test.cpp
  LIBS kobito::config)
