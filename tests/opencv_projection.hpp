// OpenCV's projection of table points through a camera model (its distortion included): the
// reference the tests hold the project's own projection, drawing and pointer against.
#pragma once

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "kobito/config/types.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::test_support {

inline std::vector<cv::Point2d> ProjectWithOpenCv(const CameraModel& c, const Pose& T_camera_table,
                                                  const std::vector<glm::dvec3>& p_table) {
  const glm::dmat3 R = glm::mat3_cast(T_camera_table.q);
  cv::Matx33d Rcv;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) Rcv(r, k) = R[k][r];
  cv::Vec3d rvec;
  cv::Rodrigues(Rcv, rvec);
  const glm::dvec3& t = T_camera_table.p;
  std::vector<cv::Point3d> obj;
  for (const auto& p : p_table) obj.emplace_back(p.x, p.y, p.z);
  const cv::Matx33d K(c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1);
  std::vector<cv::Point2d> px;
  cv::projectPoints(obj, rvec, cv::Vec3d(t.x, t.y, t.z), K,
                    std::vector<double>(c.distortion.begin(), c.distortion.end()), px);
  return px;
}

}  // namespace kobito::test_support
