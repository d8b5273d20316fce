kobito_test(runtime_tests LABEL integration
  SOURCES state_log_test.cpp cli_test.cpp
  LIBS kobito::runtime)
target_compile_definitions(runtime_tests PRIVATE KOBITO_EXE="$<TARGET_FILE:kobito>")
add_dependencies(runtime_tests kobito)
