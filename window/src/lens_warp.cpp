#include "lens_warp.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

namespace kobito::window {

LensWarp MakeLensWarp(const CameraModel& c, int cell_px) {
  LensWarp w;
  w.columns = std::max(2, static_cast<int>(std::ceil(c.width_px / double(cell_px))) + 1);
  w.rows = std::max(2, static_cast<int>(std::ceil(c.height_px / double(cell_px))) + 1);
  // Vertices on the image's outer pixel edges, so the mesh covers every pixel.
  std::vector<cv::Point2d> distorted;
  distorted.reserve(static_cast<size_t>(w.columns) * w.rows);
  for (int j = 0; j < w.rows; ++j) {
    for (int i = 0; i < w.columns; ++i) {
      distorted.emplace_back(-0.5 + c.width_px * double(i) / (w.columns - 1),
                             -0.5 + c.height_px * double(j) / (w.rows - 1));
    }
  }
  const cv::Matx33d K(c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1);
  const std::vector<double> dist(c.distortion.begin(), c.distortion.end());
  std::vector<cv::Point2d> ideal;
  cv::undistortPoints(
      distorted, ideal, K, dist, cv::noArray(), K,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));

  glm::dvec2 lo(1e30), hi(-1e30);
  for (const cv::Point2d& p : ideal) {
    lo = glm::min(lo, glm::dvec2(p.x, p.y));
    hi = glm::max(hi, glm::dvec2(p.x, p.y));
  }
  // A pixel of margin for the linear filter at the buffer's border.
  w.origin_px = glm::ivec2(glm::floor(lo)) - 2;
  w.size_px = glm::ivec2(glm::ceil(hi)) + 3 - w.origin_px;
  for (size_t k = 0; k < distorted.size(); ++k) {
    w.output_px.emplace_back(distorted[k].x, distorted[k].y);
    w.buffer_px.emplace_back(ideal[k].x - w.origin_px.x, ideal[k].y - w.origin_px.y);
  }
  return w;
}

}  // namespace kobito::window
