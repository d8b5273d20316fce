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

# kobito_fuzz(<name> SOURCES ... LIBS ... CORPUS <dir>): a libFuzzer target, built only by a
# clang build (the `fuzz` preset, scripts/fuzz), with a CTest test labelled `fuzz` that fuzzes it
# for a bounded time from the seed corpus <dir> (which it never writes to).
add_custom_target(fuzz_targets)
function(kobito_fuzz name)
  cmake_parse_arguments(ARG "" "CORPUS" "SOURCES;LIBS" ${ARGN})
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  add_dependencies(fuzz_targets ${name})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} -fsanitize=fuzzer)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/${name}_corpus)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
           $<TARGET_FILE:${name}> -max_total_time=30 -timeout=10 -rss_limit_mb=4096
           -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${name}- ${work} ${ARG_CORPUS})
  set_tests_properties(${name} PROPERTIES LABELS fuzz FIXTURES_REQUIRED ${name}_dir)
  add_test(NAME ${name}_dir COMMAND ${CMAKE_COMMAND} -E make_directory ${work})
  set_tests_properties(${name}_dir PROPERTIES LABELS fuzz FIXTURES_SETUP ${name}_dir)
endfunction()

add_subdirectory(config)
add_subdirectory(sim)
add_subdirectory(runtime)
add_subdirectory(bench)
add_subdirectory(animation)
add_subdirectory(tracking)
add_subdirectory(calibration)
add_subdirectory(render)
