#include "kobito/calibration/display_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

namespace kobito::calibration {

Result<ScreenHomography> FitScreenHomography(std::span<const PointPair> pairs,
                                             std::string_view where) {
  if (pairs.size() < 4)
    return Fail(std::string(where),
                fmt::format("{} point pair(s): a homography needs at least 4", pairs.size()));
  std::vector<cv::Point2d> camera, screen;
  for (const PointPair& p : pairs) {
    camera.emplace_back(p.camera_px.x, p.camera_px.y);
    screen.emplace_back(p.screen_px.x, p.screen_px.y);
  }
  // Three of four points on a line leave the homography undetermined.
  auto area = [](cv::Point2d a, cv::Point2d b, cv::Point2d c) {
    return std::abs((b - a).cross(c - a)) / 2;
  };
  for (const auto* side : {&camera, &screen}) {
    const auto& q = *side;
    if (std::min({area(q[0], q[1], q[2]), area(q[0], q[1], q[3]), area(q[0], q[2], q[3]),
                  area(q[1], q[2], q[3])}) < 1.0)
      return Fail(fmt::format("{}:{}", where, pairs[0].line),
                  fmt::format("three of the first four {} points lie on one line: take the "
                              "first four near the corners",
                              side == &camera ? "camera" : "screen"));
  }
  const cv::Mat H = cv::findHomography(camera, screen, 0);
  if (H.empty() || !(std::abs(H.at<double>(2, 2)) > 1e-12))
    return Fail(std::string(where), "no homography fits these point pairs");
  ScreenHomography out;
  const cv::Mat Hn = H / H.at<double>(2, 2);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.screen_from_image[c][r] = Hn.at<double>(r, c);
  std::vector<cv::Point2d> mapped;
  cv::perspectiveTransform(camera, mapped, Hn);
  double sum = 0;
  for (size_t i = 0; i < mapped.size(); ++i) {
    const double r = cv::norm(mapped[i] - screen[i]);
    out.residual_px.push_back(r);
    sum += r * r;
  }
  out.rms_px = std::sqrt(sum / double(mapped.size()));
  return out;
}

Result<void> SaveDisplaySection(const std::filesystem::path& file, const DisplayCalibration& d,
                                std::string_view comment) {
  const DisplayMapping& m = d.mapping;
  std::string s = fmt::format(
      "[display]\n# {}\nmonitor = {}\nfullscreen = {}\nrotation_deg = {}\nmirror = \"{}\"\n"
      "mapping = \"{}\"\n",
      comment, d.monitor, d.fullscreen, m.rotation_deg,
      DisplayMapping::kMirrorNames[size_t(m.mirror)], DisplayMapping::kFillNames[size_t(m.fill)]);
  if (m.fill == DisplayMapping::Fill::kHomography) {
    const glm::dmat3& h = m.screen_from_image;  // written row-major
    s += fmt::format(
        "homography = [{:.9g}, {:.9g}, {:.9g}, {:.9g}, {:.9g}, {:.9g}, {:.9g}, "
        "{:.9g}, {:.9g}]\n",
        h[0][0], h[1][0], h[2][0], h[0][1], h[1][1], h[2][1], h[0][2], h[1][2], h[2][2]);
  }
  if (d.latency_ms) s += fmt::format("latency_ms = {:.1f}\n", *d.latency_ms);
  return SaveSiteSection(file, "display", s);
}

}  // namespace kobito::calibration
