# Calibration: printable tag sheets and boards, camera intrinsics, tag layouts by bundle
# adjustment (Ceres), the site calibration file. docs/calibration.md.
find_package(Ceres REQUIRED)

kobito_module(calibration SOURCES
  src/board.cpp
  src/tag_sheet.cpp
  src/sheet_output.cpp
  src/image_file.cpp
  src/camera_calibration.cpp
  src/capture_guide.cpp
  src/synthetic_board.cpp
  src/layout_bundle.cpp
  src/layout_calibration.cpp
  src/synthetic_capture.cpp
  src/site_calibration.cpp
  src/actuator_calibration.cpp
  src/display_calibration.cpp)
target_link_libraries(kobito_calibration PUBLIC kobito::config kobito::tracking
                      PRIVATE kobito::tracking_cv kobito_opencv Ceres::ceres)
