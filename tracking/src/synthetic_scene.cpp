#include "kobito/tracking/synthetic_scene.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "kobito/tracking/cv_util.hpp"
#include "kobito/tracking/projection.hpp"
#include "kobito/tracking/tag_pattern.hpp"

namespace kobito::tracking {

Pose LookAt(const glm::dvec3& eye, const glm::dvec3& target) {
  const glm::dvec3 z = glm::normalize(target - eye);
  const glm::dvec3 x = glm::normalize(glm::cross(z, glm::dvec3(0, 1, 0)));
  const glm::dvec3 y = glm::cross(z, x);
  return {eye, glm::normalize(glm::quat_cast(glm::dmat3(x, y, z)))};
}

SceneTruth ScriptedTruth(const SceneMotion& m, double can_size_m, std::int64_t index) {
  constexpr double kTau = 2 * std::numbers::pi;
  const double t = static_cast<double>(index) / m.fps;
  SceneTruth truth;
  // The window sways slowly on incommensurate periods.
  const glm::dvec3 sway =
      m.sway_m * glm::dvec3(std::sin(kTau * t / 7.3), 0.4 * std::sin(kTau * t / 5.1),
                            0.5 * std::sin(kTau * t / 9.7));
  truth.T_table_camera = LookAt(m.eye_m + sway, m.target_m);

  glm::dvec3 p = m.can_centre_m;
  p.x += m.can_amplitude_m.x * std::sin(kTau * t / m.can_period_s.x);
  p.z += m.can_amplitude_m.y * std::sin(kTau * t / m.can_period_s.y);
  p.y = can_size_m / 2;
  glm::dquat q = glm::angleAxis(kTau * t / m.yaw_period_s, glm::dvec3(0, 1, 0));
  // A lift: up, tilted about a horizontal axis that turns from lift to lift, and back down.
  const double phase = std::fmod(t, m.lift_every_s);
  if (m.lift_duration_s > 0 && phase < m.lift_duration_s) {
    const double s = std::pow(std::sin(std::numbers::pi * phase / m.lift_duration_s), 2);
    const double axis_angle = std::floor(t / m.lift_every_s) * 2.1;
    const glm::dvec3 axis(std::cos(axis_angle), 0, std::sin(axis_angle));
    p.y += m.lift_height_m * s;
    q = glm::angleAxis(glm::radians(m.lift_tilt_deg) * s, axis) * q;
  }
  truth.T_table_can = {p, glm::normalize(q)};
  return truth;
}

// Rendering: an undistorted image is drawn on a canvas larger than the frame (barrel distortion
// pulls in content from outside the pinhole view), painter's order (table, its tags, the can's
// visible faces and their tags), then remapped through the lens distortion, blurred, exposed and
// given sensor noise. Tags are textures warped by their plane's homography; the texture level is
// chosen so a texel is at most a pixel, so edges get their partial coverage from the bilinear
// filter.
struct SceneRenderer::Impl {
  CameraModel camera;
  SceneLook look;
  glm::dvec2 table_size_m;
  double can_size_m = 0;
  TagLayout table, can;
  int total_bits = 0, border_bits = 0;  // tag width with its white border, and of the black square
  std::map<int, cv::Mat> tag_bits;      // id -> total_bits^2 CV_32F, 0 black, 1 white
  cv::Matx33d K_canvas;
  cv::Size canvas_size;
  cv::Mat map_x, map_y;  // frame pixel -> canvas pixel

  glm::dvec2 CanvasPixel(const glm::dvec3& p_camera) const {
    return {K_canvas(0, 0) * p_camera.x / p_camera.z + K_canvas(0, 2),
            K_canvas(1, 1) * p_camera.y / p_camera.z + K_canvas(1, 2)};
  }

  double Shade(const glm::dvec3& normal_table) const {
    return look.ambient +
           (1 - look.ambient) * std::max(0.0, glm::dot(normal_table, look.light_dir));
  }

  // Fills a planar polygon (camera frame), clipped at a near plane so that points behind the
  // camera do not fold over.
  void FillPolygon(cv::Mat& canvas, const std::vector<glm::dvec3>& poly, double value) const {
    constexpr double kNear = 0.02;
    std::vector<glm::dvec3> clipped;
    for (size_t i = 0; i < poly.size(); ++i) {
      const glm::dvec3 &a = poly[i], &b = poly[(i + 1) % poly.size()];
      if (a.z >= kNear) clipped.push_back(a);
      if ((a.z >= kNear) != (b.z >= kNear))
        clipped.push_back(a + (b - a) * ((kNear - a.z) / (b.z - a.z)));
    }
    if (clipped.size() < 3) return;
    constexpr int kShift = 4;
    std::vector<cv::Point> pts;
    for (const glm::dvec3& p : clipped) {
      glm::dvec2 px = CanvasPixel(p) * double(1 << kShift);
      pts.emplace_back(cv::saturate_cast<int>(px.x), cv::saturate_cast<int>(px.y));
    }
    cv::fillConvexPoly(canvas, pts, cv::Scalar(value), cv::LINE_8, kShift);
  }

  void DrawTag(cv::Mat& canvas, const Pose& T_camera_tag, const TagPlacement& tag,
               double gain) const {
    auto bits = tag_bits.find(tag.id);
    if (bits == tag_bits.end()) return;
    const double total_m = tag.size_m * total_bits / border_bits;
    const double h = total_m / 2;
    std::vector<cv::Point2f> outer;
    for (glm::dvec3 c :
         {glm::dvec3(-h, -h, 0), glm::dvec3(h, -h, 0), glm::dvec3(h, h, 0), glm::dvec3(-h, h, 0)}) {
      const glm::dvec3 pc = T_camera_tag * c;
      if (pc.z < 0.02) return;
      glm::dvec2 px = CanvasPixel(pc);
      outer.emplace_back(float(px.x), float(px.y));
    }
    const cv::Rect box = cv::boundingRect(outer) & cv::Rect(cv::Point(0, 0), canvas_size);
    if (box.empty()) return;
    // Texels per bit: the smallest power of two not below the on-screen pixels per bit.
    const double side_px = std::max(cv::norm(outer[1] - outer[0]), cv::norm(outer[3] - outer[0]));
    int per_bit = 1;
    while (per_bit < 64 && per_bit < side_px / total_bits) per_bit *= 2;
    const int n = total_bits * per_bit;
    cv::Mat texture;
    cv::resize(bits->second, texture, cv::Size(n, n), 0, 0, cv::INTER_NEAREST);
    texture = (look.tag_black + (look.tag_white - look.tag_black) * texture) * gain;
    // Texel (u, v) -> tag plane (x, y) -> canvas pixel; texel centres at (i + 0.5) / n of the
    // width.
    const cv::Matx33d A(total_m / n, 0, total_m * (0.5 / n - 0.5), 0, total_m / n,
                        total_m * (0.5 / n - 0.5), 0, 0, 1);
    const glm::dmat3 R = glm::mat3_cast(T_camera_tag.q);
    const cv::Matx33d Rt(R[0][0], R[1][0], T_camera_tag.p.x, R[0][1], R[1][1], T_camera_tag.p.y,
                         R[0][2], R[1][2], T_camera_tag.p.z);
    const cv::Matx33d shift(1, 0, -box.x, 0, 1, -box.y, 0, 0, 1);
    const cv::Matx33d H = shift * K_canvas * Rt * A;
    cv::Mat dst = canvas(box);
    cv::warpPerspective(texture, dst, H, box.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
  }
};

SceneRenderer::SceneRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SceneRenderer::~SceneRenderer() = default;
SceneRenderer::SceneRenderer(SceneRenderer&&) noexcept = default;
SceneRenderer& SceneRenderer::operator=(SceneRenderer&&) noexcept = default;

Result<SceneRenderer> SceneRenderer::Create(const TrackingConfig& tracking, const SceneLook& look,
                                            glm::dvec2 table_size_m) {
  auto impl = std::make_unique<Impl>();
  impl->camera = tracking.camera;
  impl->look = look;
  impl->table_size_m = table_size_m;
  impl->can_size_m = tracking.can_size_m;
  impl->table = tracking.table;
  impl->can = tracking.can;
  for (const TagLayout* layout : {&tracking.table, &tracking.can}) {
    for (const TagPlacement& t : layout->tags) {
      auto pattern = MakeTagPattern(tracking.detector.family, t.id);
      if (!pattern) return Fail("synthetic scene", pattern.error().message());
      impl->total_bits = pattern->total_cells;
      impl->border_bits = pattern->black_cells;
      cv::Mat(pattern->total_cells, pattern->total_cells, CV_8U, pattern->white.data())
          .convertTo(impl->tag_bits[t.id], CV_32F);
    }
  }

  // For every frame pixel, the undistorted (pinhole) pixel it sees.
  const CameraModel& c = tracking.camera;
  std::vector<cv::Point2d> frame_px;
  frame_px.reserve(size_t(c.width_px) * c.height_px);
  for (int y = 0; y < c.height_px; ++y)
    for (int x = 0; x < c.width_px; ++x) frame_px.emplace_back(x, y);
  std::vector<cv::Point2d> ideal;
  try {
    cv::undistortPoints(
        frame_px, ideal, CameraMatrix(c), DistortionVector(c), cv::noArray(), CameraMatrix(c),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  } catch (const cv::Exception& e) {
    return Fail("synthetic scene", fmt::format("cannot invert the lens distortion: {}", e.what()));
  }
  double min_x = 0, min_y = 0, max_x = c.width_px, max_y = c.height_px;
  for (const cv::Point2d& p : ideal) {
    min_x = std::min(min_x, p.x), min_y = std::min(min_y, p.y);
    max_x = std::max(max_x, p.x), max_y = std::max(max_y, p.y);
  }
  const int left = int(std::ceil(-min_x)) + 2, top = int(std::ceil(-min_y)) + 2;
  impl->canvas_size = cv::Size(left + int(std::ceil(max_x)) + 2, top + int(std::ceil(max_y)) + 2);
  impl->K_canvas = CameraMatrix(c);
  impl->K_canvas(0, 2) += left;
  impl->K_canvas(1, 2) += top;
  impl->map_x.create(c.height_px, c.width_px, CV_32F);
  impl->map_y.create(c.height_px, c.width_px, CV_32F);
  for (int y = 0; y < c.height_px; ++y)
    for (int x = 0; x < c.width_px; ++x) {
      const cv::Point2d& p = ideal[size_t(y) * c.width_px + x];
      impl->map_x.at<float>(y, x) = float(p.x + left);
      impl->map_y.at<float>(y, x) = float(p.y + top);
    }
  return SceneRenderer(std::move(impl));
}

GrayImage SceneRenderer::Render(const SceneTruth& truth, std::uint64_t noise_seed) const {
  const Impl& s = *impl_;
  cv::RNG rng(noise_seed * 2654435761u + 12345u);
  cv::Mat canvas(s.canvas_size, CV_32F, cv::Scalar(s.look.background_grey));
  const Pose T_camera_table = Inverse(truth.T_table_camera);

  const double table_gain = s.Shade({0, 1, 0});
  const double hx = s.table_size_m.x / 2, hz = s.table_size_m.y / 2;
  std::vector<glm::dvec3> top;
  for (glm::dvec3 c : {glm::dvec3(-hx, 0, -hz), glm::dvec3(hx, 0, -hz), glm::dvec3(hx, 0, hz),
                       glm::dvec3(-hx, 0, hz)})
    top.push_back(T_camera_table * c);
  s.FillPolygon(canvas, top, s.look.table_grey * table_gain);
  for (const TagPlacement& tag : s.table.tags)
    s.DrawTag(canvas, T_camera_table * tag.T_object_tag, tag, table_gain);

  // The can's faces that face the camera, each with the tags whose normal is the face's.
  const Pose T_camera_can = T_camera_table * truth.T_table_can;
  const double h = s.can_size_m / 2;
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      glm::dvec3 n(0);
      n[axis] = sign;
      const glm::dvec3 centre_cam = T_camera_can * (n * h);
      const glm::dvec3 n_cam = T_camera_can.q * n;
      if (glm::dot(n_cam, centre_cam) >= 0) continue;
      glm::dvec3 u(0), v(0);
      u[(axis + 1) % 3] = h;
      v[(axis + 2) % 3] = h;
      std::vector<glm::dvec3> face;
      for (auto [a, b] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}})
        face.push_back(T_camera_can * (n * h + double(a) * u + double(b) * v));
      const double gain = s.Shade(truth.T_table_can.q * n);
      s.FillPolygon(canvas, face, s.look.can_grey * gain);
      for (const TagPlacement& tag : s.can.tags) {
        const glm::dvec3 tag_out = tag.T_object_tag.q * glm::dvec3(0, 0, -1);
        if (glm::dot(tag_out, n) > 0.99)
          s.DrawTag(canvas, T_camera_can * tag.T_object_tag, tag, gain);
      }
    }
  }

  cv::Mat frame;
  cv::remap(canvas, frame, s.map_x, s.map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar(s.look.background_grey));
  return SensorImage(frame, s.look.blur_sigma_px, s.look.exposure_jitter, s.look.noise_sigma, rng);
}

}  // namespace kobito::tracking
