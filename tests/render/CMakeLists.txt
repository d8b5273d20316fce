kobito_test(window_unit_tests LABEL unit
  SOURCES window_settings_test.cpp lens_warp_test.cpp
  LIBS kobito::window kobito_opencv)
target_include_directories(window_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/runtime/window)

# Needs a display (scripts/test runs ctest under xvfb-run when DISPLAY is unset); Mesa llvmpipe.
kobito_test(render_tests LABEL render
  SOURCES render_scene.cpp render_test.cpp
  LIBS kobito::window kobito_opencv)
