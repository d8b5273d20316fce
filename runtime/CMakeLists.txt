find_package(CLI11 REQUIRED)

# The installation: the frame loop, the pipeline, the demo world, logging, health (shared/DESIGN.md).
kobito_module(runtime SOURCES
  src/force_experiment.cpp
  src/device_calibration/actuator_rig.cpp
  src/device_calibration/blink_test.cpp
  src/device_calibration/live_capture.cpp
  src/state_log.cpp
  src/sim_stats.cpp
  src/kobito_poses.cpp
  src/pipeline.cpp
  src/detection_source.cpp
  src/frame_loop.cpp
  src/window_sink.cpp
  src/installation_loop.cpp
  src/installation.cpp
  src/logger.cpp
  src/frame_timing.cpp
  src/output_rule.cpp
  src/faults.cpp
  src/tag_reporter.cpp
  src/stop_signals.cpp
  src/sim_data.cpp
  src/demo_world.cpp
  src/demo_drive.cpp
  src/prop_loop.cpp)
target_link_libraries(kobito_runtime PUBLIC kobito::config kobito::sim kobito::animation kobito::tracking kobito::calibration kobito::window kobito::propdrive
                      PRIVATE kobito_opencv)

# The `kobito` program (README "Commands"): cli/main.cpp and one cli/cmd_*.cpp per subcommand.
add_executable(kobito
  cli/main.cpp
  cli/cmd_demo.cpp
  cli/cmd_run.cpp
  cli/cmd_replay.cpp
  cli/cmd_sim.cpp
  cli/cmd_experiment.cpp
  cli/cmd_keyframes.cpp
  cli/cmd_track.cpp
  cli/cmd_tags.cpp
  cli/cmd_calibrate.cpp
  cli/cmd_calibrate_camera.cpp
  cli/cmd_calibrate_layout.cpp
  cli/cmd_calibrate_check.cpp
  cli/cmd_calibrate_actuator.cpp
  cli/cmd_calibrate_display.cpp)
target_include_directories(kobito PRIVATE cli)
target_link_libraries(kobito PRIVATE kobito::runtime CLI11::CLI11 kobito_opencv)
