kobito_test(calibration_tests LABEL unit
  SOURCES tag_sheet_test.cpp board_test.cpp camera_calibration_test.cpp capture_guide_test.cpp
  LIBS kobito::calibration kobito_opencv)
