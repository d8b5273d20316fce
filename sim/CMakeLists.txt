pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)

kobito_module(sim DETERMINISTIC SOURCES
  src/character_ai.cpp
  src/world.cpp
  src/scenario.cpp)
target_link_libraries(kobito_sim PUBLIC kobito::config PRIVATE PkgConfig::BULLET)
