kobito_test(window_unit_tests LABEL unit
  SOURCES window_settings_test.cpp lens_warp_test.cpp pointer_test.cpp hull_edges_test.cpp
  LIBS kobito::window kobito_opencv)
target_include_directories(window_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/runtime/window)

# Needs a display (scripts/test runs ctest under xvfb-run when DISPLAY is unset); Mesa llvmpipe.
# The overlay tests count Dear ImGui's allocations and move the cursor through GLFW.
find_package(glfw3 REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
kobito_test(render_tests LABEL render
  SOURCES render_scene.cpp render_test.cpp overlay_test.cpp guide_overlay_test.cpp
  LIBS kobito::window kobito_opencv PkgConfig::IMGUI glfw)

# The display calibration (docs/calibration.md, "Display"): the mappings on the screen, the blink
# test on a synthetic delayed loop, and `kobito calibrate display`. Needs a display.
kobito_test(display_tests LABEL render
  SOURCES render_scene.cpp display_mapping_test.cpp blink_test.cpp calibrate_display_cli_test.cpp
          motion_to_photon_test.cpp
  LIBS kobito::runtime kobito_opencv PkgConfig::IMGUI glfw)
target_include_directories(display_tests PRIVATE ${PROJECT_SOURCE_DIR}/runtime/window)
target_compile_definitions(display_tests PRIVATE KOBITO_EXE="$<TARGET_FILE:kobito>")
add_dependencies(display_tests kobito)

# `kobito calibrate camera`'s guide window (docs/calibration.md): needs a display.
kobito_test(guide_window_cli_tests LABEL render SOURCES calibrate_camera_window_cli_test.cpp
  LIBS kobito::config)
target_compile_definitions(guide_window_cli_tests PRIVATE KOBITO_EXE="$<TARGET_FILE:kobito>")
add_dependencies(guide_window_cli_tests kobito)
