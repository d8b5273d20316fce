kobito_test(sim_tests LABEL integration
  SOURCES scenario_test.cpp world_test.cpp
  LIBS kobito::sim)
kobito_test(character_ai_tests LABEL unit
  SOURCES character_ai_test.cpp
  LIBS kobito::sim)
