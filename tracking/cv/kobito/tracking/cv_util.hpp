// Conversions between the tracking types and OpenCV's, for tracking and for the modules that use
// OpenCV themselves (calibration/) through kobito::tracking_cv; not a public header of
// kobito::tracking, so OpenCV stays out of its interface.
#pragma once

#include <glm/vec2.hpp>
#include <opencv2/core.hpp>

#include "kobito/config/types.hpp"
#include "kobito/tracking/image.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::tracking {

cv::Matx33d CameraMatrix(const CameraModel& c);
cv::Mat DistortionVector(const CameraModel& c);  // 1x5 CV_64F
// Rodrigues vector and translation of T_camera_object, and back.
void ToRvecTvec(const Pose& T, cv::Vec3d& rvec, cv::Vec3d& tvec);
Pose FromRvecTvec(const cv::Vec3d& rvec, const cv::Vec3d& tvec);
// A view of the image's bytes (no copy); valid while the image lives.
cv::Mat View(const GrayImage& image);

// What the camera's optics and sensor make of an ideal CV_32F image (grey levels 0..255): a
// Gaussian blur of sigma drawn from [min, max] px, a brightness factor drawn from 1 +/-
// `exposure_jitter`, Gaussian noise of `noise_sigma` grey levels, then 8 bits. `image` is
// changed on the way. The draws come from `rng` in that order, for reproducible frames.
GrayImage SensorImage(cv::Mat& image, glm::dvec2 blur_sigma_px, double exposure_jitter,
                      double noise_sigma, cv::RNG& rng);

}  // namespace kobito::tracking
