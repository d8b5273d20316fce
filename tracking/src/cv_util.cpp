#include "kobito/tracking/cv_util.hpp"

#include <glm/gtc/matrix_transform.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace kobito::tracking {

cv::Matx33d CameraMatrix(const CameraModel& c) {
  return {c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1};
}

cv::Mat DistortionVector(const CameraModel& c) {
  cv::Mat d(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(i) = c.distortion[i];
  return d;
}

void ToRvecTvec(const Pose& T, cv::Vec3d& rvec, cv::Vec3d& tvec) {
  const glm::dmat3 R = glm::mat3_cast(T.q);
  cv::Matx33d Rcv;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Rcv(r, c) = R[c][r];  // GLM is column-major
  cv::Rodrigues(Rcv, rvec);
  tvec = {T.p.x, T.p.y, T.p.z};
}

Pose FromRvecTvec(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  cv::Matx33d Rcv;
  cv::Rodrigues(rvec, Rcv);
  glm::dmat3 R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R[c][r] = Rcv(r, c);
  return {{tvec[0], tvec[1], tvec[2]}, glm::normalize(glm::quat_cast(R))};
}

cv::Mat View(const GrayImage& image) {
  return cv::Mat(image.height, image.width, CV_8UC1,
                 const_cast<std::uint8_t*>(image.pixels.data()));
}

GrayImage SensorImage(cv::Mat& image, glm::dvec2 blur_sigma_px, double exposure_jitter,
                      double noise_sigma, cv::RNG& rng) {
  const double sigma = rng.uniform(blur_sigma_px.x, blur_sigma_px.y + 1e-9);
  if (sigma > 0.05) cv::GaussianBlur(image, image, cv::Size(0, 0), sigma);
  image *= 1.0 + rng.uniform(-exposure_jitter, exposure_jitter + 1e-12);
  if (noise_sigma > 0) {
    cv::Mat noise(image.size(), CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_sigma);
    image += noise;
  }
  GrayImage out;
  out.width = image.cols;
  out.height = image.rows;
  out.pixels.resize(size_t(out.width) * out.height);
  image.convertTo(View(out), CV_8U);
  return out;
}

}  // namespace kobito::tracking
