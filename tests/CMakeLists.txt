find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

# kobito_test(<name> LABEL unit|integration|render|hardware SOURCES ... LIBS ...)
# One GoogleTest executable; each TEST becomes a CTest test carrying LABEL.
function(kobito_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE KOBITO_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

# kobito_bench(<name> SOURCES ... LIBS ...): a Google Benchmark executable, built but not run by CTest.
function(kobito_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark)
endfunction()

add_subdirectory(config)
add_subdirectory(sim)
add_subdirectory(runtime)
add_subdirectory(bench)
add_subdirectory(animation)
add_subdirectory(tracking)
