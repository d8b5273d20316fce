kobito_test(window_unit_tests LABEL unit
  SOURCES lens_warp_test.cpp pointer_test.cpp overlay_hull_edges_test.cpp
  LIBS kobito::window kobito_opencv)
target_include_directories(window_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/window/src)

# Needs a display (scripts/test runs ctest under xvfb-run when DISPLAY is unset); Mesa llvmpipe.
# The overlay tests count Dear ImGui's allocations and move the cursor through GLFW.
find_package(glfw3 REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
kobito_test(render_tests LABEL render
  SOURCES render_scene.cpp window_test.cpp overlay_test.cpp overlay_guide_test.cpp
  LIBS kobito::window kobito_opencv PkgConfig::IMGUI glfw)

