kobito_test(runtime_tests LABEL integration
  SOURCES state_log_test.cpp cli_test.cpp hostile_input_cli_test.cpp signals_cli_test.cpp
          demo_world_test.cpp installation_test.cpp logger_test.cpp gait_test.cpp
          force_experiment_test.cpp frame_timing_test.cpp frame_loop_test.cpp
          output_rule_cli_test.cpp schema_bounds_test.cpp faults_test.cpp disk_full_test.cpp
  LIBS kobito::runtime)
target_compile_definitions(runtime_tests PRIVATE KOBITO_EXE="$<TARGET_FILE:kobito>")
# schema_bounds_test walks the data files with toml++ as the reader includes it (config/src/toml.hpp).
target_include_directories(runtime_tests PRIVATE ${PROJECT_SOURCE_DIR}/config/src)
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

# The typed loaders of every TOML file a user hands the program, seeded with config/default.
kobito_fuzz(config_loaders_fuzz SOURCES config_loaders_fuzz.cpp
  LIBS kobito::calibration kobito::propdrive kobito::window
  CORPUS ${PROJECT_SOURCE_DIR}/config/default DICT ${PROJECT_SOURCE_DIR}/tests/fuzz/toml.dict)

# Issue 5's acceptance of `kobito demo`: runs it for 10 s and checks its screenshot against its
# state log and its camera frame. Needs a display (scripts/test provides Xvfb).
kobito_test(demo_tests LABEL render
  SOURCES demo_acceptance_test.cpp experiment_sheet_test.cpp
  LIBS kobito::runtime kobito_opencv)
target_compile_definitions(demo_tests PRIVATE KOBITO_EXE="$<TARGET_FILE:kobito>")
add_dependencies(demo_tests kobito)

add_test(NAME ReplayCli.FramesEveryWritesCameraSizedPngs
         COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0
                 ${CMAKE_COMMAND} -DKOBITO=$<TARGET_FILE:kobito> -DTRACK=${PROJECT_SOURCE_DIR}/tests/data/replay/demo_10s.ktt
                 -DGOLDEN=${PROJECT_SOURCE_DIR}/tests/data/replay/demo_10s.state.sha256
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/replay_frames -P ${CMAKE_CURRENT_SOURCE_DIR}/replay_frames_test.cmake)
set_tests_properties(ReplayCli.FramesEveryWritesCameraSizedPngs PROPERTIES LABELS render)

# Issue 6's acceptance of the closed prop-drive loop: `kobito demo`'s wiring without a window
# (the real can follows the virtual can, a visitor makes the drive yield, an untouched can stays),
# and `kobito run`'s visual-only start.
kobito_test(prop_loop_tests LABEL integration SOURCES prop_loop_test.cpp LIBS kobito::runtime)

# The accelerated soak (docs/faults.md, "The soak"): three simulated minutes (about 8 CPU minutes
# on the debug build; five would take 13) of the headless demo
# under a dense fault schedule on this build; fails on a crash, a frame more than 1 s after the
# last outside an injected outage, or an unplug not recovered from. RSS growth is not judged here:
# ASan's quarantine grows for longer than the run (scripts/soak on the release build judges it).
add_test(NAME Soak.ThreeSimulatedMinutes
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/soak --hours 0.05 --kobito $<TARGET_FILE:kobito>
                 --out ${CMAKE_CURRENT_BINARY_DIR}/soak.json --max-rss-growth 1000
                 --faults "camera-unplug:every=60s,for=3s;stall:every=50s,for=2s;drop:p=0.01;garbage:p=0.01;truncate:p=0.01;occlude:every=30s,for=5s;drive-unplug:every=90s,for=3s;drive-corrupt:p=0.001;drive-drop:p=0.001;drive-delay:every=70s,for=5s,ms=100;nan-body:every=40s;slow-frame:every=45s,ms=200")
# The longest test: started first (COST), it runs beside the others.
set_tests_properties(Soak.ThreeSimulatedMinutes PROPERTIES LABELS soak TIMEOUT 1800 COST 100000)

# The display calibration (docs/calibration.md, "Display"): the mappings on the screen, the blink
# test on a synthetic delayed loop, and `kobito calibrate display`. Needs a display; uses the
# window tests' scene (tests/window/render_scene) and the window's pointer math (window/src).
find_package(glfw3 REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
kobito_test(display_tests LABEL render
  SOURCES ${PROJECT_SOURCE_DIR}/tests/window/render_scene.cpp display_mapping_test.cpp
          blink_test.cpp calibrate_display_cli_test.cpp motion_to_photon_test.cpp
  LIBS kobito::runtime kobito_opencv PkgConfig::IMGUI glfw)
target_include_directories(display_tests PRIVATE ${PROJECT_SOURCE_DIR}/window/src
                                                 ${PROJECT_SOURCE_DIR}/tests/window)
target_compile_definitions(display_tests PRIVATE KOBITO_EXE="$<TARGET_FILE:kobito>")
add_dependencies(display_tests kobito)

# `kobito calibrate camera`'s guide window (docs/calibration.md): needs a display.
kobito_test(guide_window_cli_tests LABEL render SOURCES calibrate_camera_window_cli_test.cpp
  LIBS kobito::config)
target_compile_definitions(guide_window_cli_tests PRIVATE KOBITO_EXE="$<TARGET_FILE:kobito>")
add_dependencies(guide_window_cli_tests kobito)
