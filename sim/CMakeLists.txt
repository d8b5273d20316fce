pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)

kobito_module(sim DETERMINISTIC SOURCES
  src/character_ai.cpp
  src/bullet_world.cpp
  src/world.cpp
  src/prop_coupling.cpp
  src/ragdoll_baseline.cpp
  src/scenario.cpp)
target_link_libraries(kobito_sim PUBLIC kobito::config PRIVATE PkgConfig::BULLET)
