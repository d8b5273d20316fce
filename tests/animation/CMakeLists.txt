kobito_test(animation_tests LABEL unit
  SOURCES skeleton_test.cpp keyframe_set_test.cpp validation_test.cpp state_map_test.cpp
    animator_test.cpp containment_test.cpp
  LIBS kobito::animation)

kobito_bench(animation_bench SOURCES ../bench/animation_bench.cpp LIBS kobito::animation)
