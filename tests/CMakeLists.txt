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

# kobito_fuzz(<name> SOURCES ... LIBS ... CORPUS <dir>... [DICT <file>]): a fuzz target for a
# parser, LLVMFuzzerTestOneInput in SOURCES, with its seed corpora (read-only) and a libFuzzer
# dictionary. Its regression corpus is tests/data/fuzz/<name>/ (inputs that once crashed it).
# - clang builds (the `fuzz` preset): a libFuzzer executable; scripts/fuzz runs it, reading the
#   list of targets from build/fuzz/fuzz_targets.tsv.
# - other builds (debug, CI): <name>_replay, the same source with fuzz/replay_main.cpp, runs the
#   target once on every seed and regression input; a CTest test labelled `fuzz-corpus`.
add_custom_target(fuzz_targets)
function(kobito_fuzz name)
  cmake_parse_arguments(ARG "" "DICT" "SOURCES;LIBS;CORPUS" ${ARGN})
  set(regression ${PROJECT_SOURCE_DIR}/tests/data/fuzz/${name})
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_executable(${name}_replay ${ARG_SOURCES} ${PROJECT_SOURCE_DIR}/tests/fuzz/replay_main.cpp)
    target_link_libraries(${name}_replay PRIVATE ${ARG_LIBS})
    target_include_directories(${name}_replay PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    add_test(NAME FuzzCorpus.${name} COMMAND ${name}_replay ${ARG_CORPUS} ${regression})
    set_tests_properties(FuzzCorpus.${name} PROPERTIES LABELS fuzz-corpus TIMEOUT 60)
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  add_dependencies(fuzz_targets ${name})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  list(JOIN ARG_CORPUS "|" corpus)
  set_property(GLOBAL APPEND_STRING PROPERTY KOBITO_FUZZ_TARGETS
               "${name}\t$<TARGET_FILE:${name}>\t${corpus}|${regression}\t${ARG_DICT}\n")
endfunction()

add_subdirectory(config)
add_subdirectory(sim)
add_subdirectory(runtime)
add_subdirectory(bench)
add_subdirectory(animation)
add_subdirectory(tracking)
add_subdirectory(calibration)
add_subdirectory(propdrive)
add_subdirectory(window)

# The fuzz targets for scripts/fuzz: name, executable, seed and regression corpora (|), dictionary.
get_property(fuzz_targets GLOBAL PROPERTY KOBITO_FUZZ_TARGETS)
if(fuzz_targets)
  file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/fuzz_targets.tsv CONTENT "${fuzz_targets}")
endif()
