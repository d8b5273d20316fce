kobito_test(sim_tests LABEL integration
  SOURCES scenario_test.cpp world_test.cpp prop_coupling_test.cpp
  LIBS kobito::sim)
kobito_test(character_ai_tests LABEL unit
  SOURCES character_ai_test.cpp
  LIBS kobito::sim)
kobito_test(prop_coupling_tests LABEL unit
  SOURCES prop_coupling_unit_test.cpp
  LIBS kobito::sim)
