# Calibration: tag layouts by bundle adjustment (Ceres), the site calibration file.
# docs/calibration.md.
find_package(Ceres REQUIRED)

kobito_module(calibration SOURCES
  src/layout_calibration.cpp
  src/synthetic_capture.cpp
  src/site_calibration.cpp
  src/intrinsics_yaml.cpp)
target_link_libraries(kobito_calibration PUBLIC kobito::config kobito::tracking
                      PRIVATE kobito_opencv Ceres::ceres)
