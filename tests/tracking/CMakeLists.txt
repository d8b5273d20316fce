kobito_test(tracking_tests LABEL unit
  SOURCES detector_test.cpp accuracy_test.cpp tracker_test.cpp
  LIBS kobito::tracking)
