kobito_test(tracking_tests LABEL unit
  SOURCES detector_test.cpp accuracy_test.cpp tracker_test.cpp tag_track_test.cpp
          frame_source_test.cpp v4l2_source_test.cpp prop_filter_test.cpp tracking_config_test.cpp
          layout_file_test.cpp
          pose_log_test.cpp tag_track_disk_full_test.cpp
  LIBS kobito::tracking kobito_opencv)

kobito_fuzz(tag_track_fuzz SOURCES tag_track_fuzz.cpp LIBS kobito::tracking
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/../data/tracking/tag_track_corpus)
kobito_fuzz(camera_yaml_fuzz SOURCES camera_yaml_fuzz.cpp LIBS kobito::tracking
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/../data/tracking/camera_yaml_corpus
  DICT ${PROJECT_SOURCE_DIR}/tests/fuzz/opencv_storage.dict)

kobito_bench(tracking_bench SOURCES tracking_bench.cpp LIBS kobito::tracking)

kobito_test(tracking_cli_tests LABEL integration SOURCES track_cli_test.cpp LIBS kobito::tracking)
target_compile_definitions(tracking_cli_tests PRIVATE KOBITO_EXE="$<TARGET_FILE:kobito>")
add_dependencies(tracking_cli_tests kobito)

kobito_test(tracking_hardware_tests LABEL hardware SOURCES v4l2_hardware_test.cpp LIBS kobito::tracking)
