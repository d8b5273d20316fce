# Tracking: frame sources, AprilTag detection, object poses from tag layouts, prop state, tag tracks.
# OpenCV comes from Debian's split -dev packages (no OpenCVConfig.cmake there), so the few
# libraries used are found one by one.
find_package(apriltag REQUIRED)
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
add_library(kobito_opencv INTERFACE)
target_include_directories(kobito_opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
foreach(part core imgproc calib3d videoio imgcodecs)
  find_library(OPENCV_${part}_LIBRARY opencv_${part} REQUIRED)
  target_link_libraries(kobito_opencv INTERFACE ${OPENCV_${part}_LIBRARY})
endforeach()

kobito_module(tracking SOURCES
  src/tracking_def.cpp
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
  src/frame_source.cpp
  src/v4l2_source.cpp)
target_link_libraries(kobito_tracking PUBLIC kobito::config PRIVATE kobito_opencv apriltag::apriltag)
