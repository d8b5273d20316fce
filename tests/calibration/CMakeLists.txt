kobito_test(calibration_tests LABEL unit
  SOURCES tag_sheet_test.cpp board_test.cpp camera_calibration_test.cpp capture_guide_test.cpp
          layout_calibration_test.cpp site_calibration_test.cpp actuator_fit_test.cpp
  LIBS kobito::calibration kobito_opencv)

kobito_test(calibration_cli_tests LABEL integration SOURCES calibrate_cli_test.cpp calibrate_layout_cli_test.cpp
  LIBS kobito::calibration kobito_opencv)
target_compile_definitions(calibration_cli_tests PRIVATE KOBITO_EXE="$<TARGET_FILE:kobito>")
add_dependencies(calibration_cli_tests kobito)

kobito_test(calibrate_actuator_cli_tests LABEL integration SOURCES calibrate_actuator_cli_test.cpp
  LIBS kobito::calibration)
target_compile_definitions(calibrate_actuator_cli_tests PRIVATE KOBITO_EXE="$<TARGET_FILE:kobito>")
add_dependencies(calibrate_actuator_cli_tests kobito)
