#include "kobito/calibration/display_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <sstream>

#include "kobito/config/reader.hpp"

namespace kobito::calibration {

Result<std::vector<PointPair>> LoadPointPairs(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return Fail(file.string(), "cannot read the point pairs file");
  std::vector<PointPair> pairs;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    line = line.substr(0, line.find('#'));
    std::ranges::replace(line, ',', ' ');
    std::istringstream fields(line);
    std::vector<double> v;
    std::string word;
    while (fields >> word) {
      double x = 0;
      const char* end = word.data() + word.size();
      const auto [at, ec] = std::from_chars(word.data(), end, x);
      if (ec != std::errc() || at != end || !std::isfinite(x))
        return Fail(fmt::format("{}:{}", file.string(), number),
                    fmt::format("'{}' is not a number", word));
      v.push_back(x);
    }
    if (v.empty()) continue;
    if (v.size() != 4)
      return Fail(fmt::format("{}:{}", file.string(), number),
                  fmt::format("expected 4 numbers (camera_x camera_y screen_x screen_y), got {}",
                              v.size()));
    pairs.push_back({{v[0], v[1]}, {v[2], v[3]}, number});
  }
  if (pairs.size() < 4)
    return Fail(file.string(),
                fmt::format("{} point pair(s): a homography needs at least 4, spread over the "
                            "screen",
                            pairs.size()));
  return pairs;
}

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

Result<BlinkTestDef> LoadBlinkTestDef(const std::filesystem::path& file) {
  auto doc = LoadToml(file);
  if (!doc) return std::unexpected(doc.error());
  TableReader blink = doc->root().Table("blink");
  BlinkTestDef d;
  d.blinks = blink.Integer("blinks", Between(3, 1000));
  d.settle_frames = blink.Integer("settle_frames", Between(3, 10000));
  d.max_wait_frames = blink.Integer("max_wait_frames", Between(1, 10000));
  d.hold_frames = blink.Integer("hold_frames", Between(0, 10000));
  d.cell_px = blink.Integer("cell_px", Between(1, 1024));
  d.min_contrast = blink.Number("min_contrast", {.min = 0.0, .max = 255.0, .min_open = true});
  d.min_cells = blink.Integer("min_cells", Between(1, 1000000));
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return d;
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
