find_package(CLI11 REQUIRED)

# Subcommands and the wiring between modules; each cmd_*.cpp adds one `kobito` subcommand.
kobito_module(runtime SOURCES
  src/cmd_demo.cpp
  src/cmd_run.cpp
  src/cmd_replay.cpp
  src/cmd_sim.cpp
  src/cmd_experiment.cpp
  src/force_experiment.cpp
  src/cmd_keyframes.cpp
  src/cmd_track.cpp
  src/cmd_tags.cpp
  src/cmd_calibrate.cpp
  src/cmd_calibrate_camera.cpp
  src/cmd_calibrate_layout.cpp
  src/cmd_calibrate_check.cpp
  src/cmd_calibrate_actuator.cpp
  src/cmd_calibrate_display.cpp
  src/display_calibration.cpp
  src/state_log.cpp
  src/sim_stats.cpp
  src/kobito_poses.cpp
  src/pipeline.cpp
  src/live_loop.cpp
  src/replay.cpp
  src/installation.cpp
  src/logger.cpp
  src/frame_timing.cpp
  src/partial_file.cpp
  src/tag_reporter.cpp
  src/stop_signals.cpp
  src/sim_data.cpp
  src/demo_world.cpp
  src/demo_drive.cpp
  src/prop_loop.cpp)
target_link_libraries(kobito_runtime PUBLIC kobito::config kobito::sim kobito::animation kobito::tracking kobito::calibration kobito::window kobito::propdrive CLI11::CLI11
                      PRIVATE kobito_opencv)

add_executable(kobito src/main.cpp)
target_include_directories(kobito PRIVATE src)
target_link_libraries(kobito PRIVATE kobito::runtime)

