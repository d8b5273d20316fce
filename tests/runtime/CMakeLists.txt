kobito_test(runtime_tests LABEL integration
  SOURCES state_log_test.cpp cli_test.cpp demo_world_test.cpp installation_test.cpp logger_test.cpp
          frame_timing_test.cpp partial_file_test.cpp live_loop_test.cpp
  LIBS kobito::runtime)
target_compile_definitions(runtime_tests PRIVATE KOBITO_EXE="$<TARGET_FILE:kobito>")
add_dependencies(runtime_tests kobito)

# Mesa's GL driver, unloaded at exit, leaves 112 bytes that LeakSanitizer reports as leaked from
# an unknown module; the demo's own allocations are checked by the other suites.
add_test(NAME DemoCli.RunsThePipelineAndWritesScreenshotAndStateLog
         COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0
                 ${CMAKE_COMMAND} -DKOBITO=$<TARGET_FILE:kobito> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/demo
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.cmake)
set_tests_properties(DemoCli.RunsThePipelineAndWritesScreenshotAndStateLog PROPERTIES LABELS render)

add_test(NAME ReplayCli.CommittedTrackMatchesItsGoldenStateLog
         COMMAND ${CMAKE_COMMAND} -DKOBITO=$<TARGET_FILE:kobito> -DTRACK=${PROJECT_SOURCE_DIR}/tests/data/replay/demo_10s.ktt
                 -DGOLDEN=${PROJECT_SOURCE_DIR}/tests/data/replay/demo_10s.state.sha256
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/replay -P ${CMAKE_CURRENT_SOURCE_DIR}/replay_test.cmake)
set_tests_properties(ReplayCli.CommittedTrackMatchesItsGoldenStateLog PROPERTIES LABELS integration)

  SOURCES state_log_test.cpp cli_test.cpp demo_world_test.cpp installation_test.cpp logger_test.cpp
          frame_timing_test.cpp partial_file_test.cpp live_loop_test.cpp
