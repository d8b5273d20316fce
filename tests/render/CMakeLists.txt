kobito_test(window_settings_tests LABEL unit
  SOURCES window_settings_test.cpp
  LIBS kobito::window)

# Needs a display (scripts/test runs ctest under xvfb-run when DISPLAY is unset); Mesa llvmpipe.
kobito_test(render_tests LABEL render
  SOURCES render_test.cpp
  LIBS kobito::window kobito_opencv)
