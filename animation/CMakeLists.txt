find_package(TinyGLTF REQUIRED)

kobito_module(animation DETERMINISTIC SOURCES
  src/skeleton.cpp
  src/model.cpp
  src/keyframe_set.cpp
  src/state_map.cpp
  src/animator.cpp)
target_link_libraries(kobito_animation PUBLIC kobito::config PRIVATE TinyGLTF::TinyGLTF)
