# Tracking: frame sources, AprilTag detection, object poses from tag layouts, prop state, tag tracks.
# OpenCV comes from Debian's split -dev packages (no OpenCVConfig.cmake there), so the few
# libraries used are found one by one.
find_package(apriltag REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)  # apriltag_ros tag bundles
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
add_library(kobito_opencv INTERFACE)
target_include_directories(kobito_opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
foreach(part core imgproc calib3d videoio imgcodecs)
  find_library(OPENCV_${part}_LIBRARY opencv_${part} REQUIRED)
  target_link_libraries(kobito_opencv INTERFACE ${OPENCV_${part}_LIBRARY})
endforeach()

kobito_module(tracking SOURCES
  src/tracking_config.cpp
  src/layout_file.cpp
  src/camera_yaml.cpp
  src/tag_pattern.cpp
  src/camera_math.cpp
  src/cv_util.cpp
  src/image.cpp
  src/synthetic_scene.cpp
  src/detector.cpp
  src/object_pose.cpp
  src/prop_filter.cpp
  src/tracker.cpp
  src/tag_track.cpp
  src/pose_log.cpp
  src/detection_log.cpp
  src/frame_source.cpp
  src/v4l2_source.cpp)
target_link_libraries(kobito_tracking PUBLIC kobito::config PRIVATE kobito_opencv apriltag::apriltag
                                                               PkgConfig::YAML)
target_include_directories(kobito_tracking PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cv)

# OpenCV views of the tracking types (cv/kobito/tracking/cv_util.hpp) for modules that use OpenCV
# themselves; kept apart from include/ so that kobito::tracking's interface has no OpenCV.
add_library(kobito_tracking_cv INTERFACE)
add_library(kobito::tracking_cv ALIAS kobito_tracking_cv)
target_include_directories(kobito_tracking_cv INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/cv)
target_link_libraries(kobito_tracking_cv INTERFACE kobito::tracking kobito_opencv)
