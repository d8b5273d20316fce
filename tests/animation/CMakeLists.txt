kobito_test(animation_tests LABEL unit
  SOURCES skeleton_test.cpp animator_test.cpp
  LIBS kobito::animation)
