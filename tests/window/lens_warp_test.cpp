// The lens warp grid against OpenCV: between grid vertices the CG buffer position is interpolated
// linearly; it must stay within a small fraction of a pixel of the exact undistortion.
#include "lens_warp.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <random>

#include "kobito/config/data_dir.hpp"

namespace kobito::window {
namespace {

TEST(LensWarp, InterpolatedMapMatchesOpenCvUndistortion) {
  auto camera = LoadCameraToml(DefaultDataDir() / "tracking/camera.toml");
  ASSERT_TRUE(camera) << camera.error().message();
  const LensWarp w = MakeLensWarp(*camera, 16);
  const cv::Matx33d K(camera->fx_px, 0, camera->cx_px, 0, camera->fy_px, camera->cy_px, 0, 0, 1);
  const std::vector<double> dist(camera->distortion.begin(), camera->distortion.end());

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-0.5, camera->width_px - 0.5),
      uy(-0.5, camera->height_px - 0.5);
  std::vector<cv::Point2d> px, ideal;
  for (int i = 0; i < 20000; ++i) px.emplace_back(ux(rng), uy(rng));
  cv::undistortPoints(
      px, ideal, K, dist, cv::noArray(), K,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  const double cell_x = double(camera->width_px) / (w.columns - 1);
  const double cell_y = double(camera->height_px) / (w.rows - 1);
  double worst = 0, largest_shift = 0;
  for (size_t k = 0; k < px.size(); ++k) {
    // Bilinear in the cell; the mesh's two triangles per cell differ from it by less than this
    // test's bound wherever the map is this smooth.
    const double gx = (px[k].x + 0.5) / cell_x, gy = (px[k].y + 0.5) / cell_y;
    const int i = std::min(int(gx), w.columns - 2), j = std::min(int(gy), w.rows - 2);
    const double fx = gx - i, fy = gy - j;
    auto at = [&](int a, int b) { return glm::dvec2(w.buffer_px[size_t(b) * w.columns + a]); };
    const glm::dvec2 b = (1 - fy) * ((1 - fx) * at(i, j) + fx * at(i + 1, j)) +
                         fy * ((1 - fx) * at(i, j + 1) + fx * at(i + 1, j + 1));
    const glm::dvec2 exact(ideal[k].x - w.origin_px.x, ideal[k].y - w.origin_px.y);
    worst = std::max(worst, glm::distance(b, exact));
    largest_shift = std::max(largest_shift, glm::distance(glm::dvec2(ideal[k].x, ideal[k].y),
                                                          glm::dvec2(px[k].x, px[k].y)));
    ASSERT_GE(exact.x, 0.0);
    ASSERT_GE(exact.y, 0.0);
    ASSERT_LT(exact.x, w.size_px.x - 1.0);
    ASSERT_LT(exact.y, w.size_px.y - 1.0);
  }
  std::printf(
      "lens warp: distortion moves pixels up to %.1f px; grid interpolation error up to %.3f px "
      "(buffer %dx%d)\n",
      largest_shift, worst, w.size_px.x, w.size_px.y);
  EXPECT_LT(worst, 0.1);
}

}  // namespace
}  // namespace kobito::window
