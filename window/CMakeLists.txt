# The Kobito Window (docs/kobito-window.md): GLFW window, OpenGL 3.3 core through libepoxy.
# Public headers in include/kobito/window/: the window, its settings, the scene it draws.
find_package(glfw3 REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
# Dear ImGui 1.86 (Debian libimgui-dev): the core and its OpenGL 3 backend are in libimgui.a.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

kobito_module(window SOURCES
  src/settings.cpp
  src/lens_warp.cpp
  src/gl_objects.cpp
  src/pointer.cpp
  src/overlay.cpp
  src/gpu_resources.cpp
  src/window.cpp)
target_link_libraries(kobito_window
  PUBLIC kobito::config kobito::animation kobito::tracking
  PRIVATE glfw PkgConfig::EPOXY PkgConfig::IMGUI kobito_opencv)
