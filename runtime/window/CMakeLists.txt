# The Kobito Window (docs/kobito-window.md): GLFW window, OpenGL 3.3 core through libepoxy.
# Public header: runtime/include/kobito/runtime/kobito_window.hpp.
find_package(glfw3 REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
# Dear ImGui 1.86 (Debian libimgui-dev): the core and its OpenGL 3 backend are in libimgui.a.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

add_library(kobito_window STATIC
  window_settings.cpp
  lens_warp.cpp
  gl_objects.cpp
  pointer.cpp
  overlay.cpp
  kobito_window.cpp)
add_library(kobito::window ALIAS kobito_window)
target_include_directories(kobito_window PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_link_libraries(kobito_window
  PUBLIC kobito::config kobito::animation kobito::tracking
  PRIVATE glfw PkgConfig::EPOXY PkgConfig::IMGUI kobito_opencv)
