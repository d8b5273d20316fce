// Issue 5's acceptance of `kobito demo` (label render: needs a display, Xvfb with Mesa in CI):
// after 10 s with the scripted visitor, the screenshot has Kobito-coloured pixels within 3 px of
// each Kobito's position in the state log projected by OpenCV's projectPoints (distortion
// included); outside the CG it is the synthetic camera's frame (PSNR > 35 dB); the table under
// each Kobito is darkened by its shadow.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../opencv_projection.hpp"
#include "../run_kobito.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/config/kobito_def.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/tracking/projection.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tracking_config.hpp"
#include "kobito/window/window.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

glm::dvec3 Vec(const nlohmann::json& a) { return {a[0], a[1], a[2]}; }
glm::dquat Quat(const nlohmann::json& a) { return {a[0], a[1], a[2], a[3]}; }

struct Scene {
  CameraModel camera;
  Pose T_camera_table;  // the synthetic camera's (static in the demo)
  Pose T_table_can;
  double can_size_m;
  std::vector<Pose> kobitos;
};

std::vector<cv::Point2d> ProjectCv(const Scene& s, const std::vector<glm::dvec3>& p_table) {
  return test_support::ProjectWithOpenCv(s.camera, s.T_camera_table, p_table);
}

// The table point seen at every pixel (rows of the image), through the lens distortion.
std::vector<glm::dvec3> TableUnderPixels(const Scene& s) {
  const auto& c = s.camera;
  std::vector<cv::Point2d> px, ideal;
  for (int y = 0; y < c.height_px; ++y)
    for (int x = 0; x < c.width_px; ++x) px.emplace_back(x, y);
  const cv::Matx33d K(c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1);
  cv::undistortPoints(px, ideal, K, std::vector<double>(c.distortion.begin(), c.distortion.end()));
  const Pose T_table_camera = tr::Inverse(s.T_camera_table);
  std::vector<glm::dvec3> out;
  out.reserve(px.size());
  for (const cv::Point2d& n : ideal) {
    const glm::dvec3 dir = T_table_camera.q * glm::dvec3(n.x, n.y, 1.0);
    out.push_back(dir.y < 0 ? T_table_camera.p - dir * (T_table_camera.p.y / dir.y)
                            : glm::dvec3(INFINITY));
  }
  return out;
}

// The axis-aligned box [lo, hi] (table frame) as the pixel rectangle it covers, grown by 3 px.
cv::Rect BoxInImage(const Scene& s, const glm::dvec3& lo, const glm::dvec3& hi) {
  std::vector<glm::dvec3> corners;
  for (int i = 0; i < 8; ++i)
    corners.push_back({i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z});
  std::vector<cv::Point2f> px;
  for (const cv::Point2d& p : ProjectCv(s, corners)) px.emplace_back(float(p.x), float(p.y));
  cv::Rect r = cv::boundingRect(px);
  r -= cv::Point(3, 3);
  r += cv::Size(6, 6);
  return r & cv::Rect(0, 0, s.camera.width_px, s.camera.height_px);
}

bool KobitoColoured(const cv::Vec3b& p) {
  return std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}) > 40;
}
double Grey(const cv::Vec3b& p) { return (p[0] + p[1] + p[2]) / 3.0; }

// Does the ray origin + t dir, 0 <= t <= t_max (table frame), pass through the can grown by
// grow_m on every side?
bool RayHitsCan(const Scene& s, const glm::dvec3& origin, const glm::dvec3& dir, double t_max,
                double grow_m) {
  const Pose T_can_table = tr::Inverse(s.T_table_can);
  const glm::dvec3 o = T_can_table * origin, d = T_can_table.q * dir;
  const double h = s.can_size_m / 2 + grow_m;
  double t0 = 0, t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (std::abs(o[a]) > h) return false;
      continue;
    }
    double lo = (-h - o[a]) / d[a], hi = (h - o[a]) / d[a];
    if (lo > hi) std::swap(lo, hi);
    t0 = std::max(t0, lo), t1 = std::min(t1, hi);
  }
  return t0 < t1;
}

bool BehindTheCan(const Scene& s, const glm::dvec3& p_table) {
  const glm::dvec3 eye = tr::Inverse(s.T_camera_table).p;
  return RayHitsCan(s, eye, p_table - eye, 1.0, 0.0);
}

// Distance on the table from p to the shadow the light casts of segment a-b (table frame).
double ToShadowOf(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                  const glm::dvec3& light) {
  auto on_table = [&](const glm::dvec3& q) { return q - light * (q.y / light.y); };
  const glm::dvec3 sa = on_table(a), sb = on_table(b);
  const double t = std::clamp(glm::dot(p - sa, sb - sa) / glm::dot(sb - sa, sb - sa), 0.0, 1.0);
  return glm::distance(p, sa + t * (sb - sa));
}

TEST(DemoCli, TenSecondsShowKobitosRegisteredOverTheCameraFrameWithShadows) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("kobito_demo_acceptance_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string shot = (dir / "out.png").string(), frame_png = (dir / "frame.png").string(),
                    log = (dir / "state.jsonl").string();
  // Mesa's GL driver, unloaded at exit, leaves allocations LeakSanitizer cannot attribute.
  const test_support::Output r =
      test_support::RunKobito("demo --seconds 10 --headless --screenshot " + shot + " --out " +
                                  log + " --frame " + frame_png,
                              "ASAN_OPTIONS=detect_leaks=0");
  ASSERT_EQ(r.exit_code, 0) << r.text;
  ASSERT_NE(r.text.find("demo: 300 frames"), std::string::npos) << r.text;

  const auto data = DefaultDataDir();
  auto world = LoadWorldDef(data / "world.toml");
  ASSERT_TRUE(world) << world.error().message();
  auto tracking = tr::LoadTrackingConfig(data / "tracking/tracking.toml", world->can_size_m);
  ASSERT_TRUE(tracking) << tracking.error().message();
  auto synthetic = LoadSyntheticSceneDef(data / "tracking/synthetic.toml");
  ASSERT_TRUE(synthetic) << synthetic.error().message();
  ASSERT_EQ(synthetic->motion.sway_m, 0.0) << "the test takes the demo camera to be static";
  auto character = LoadCharacterDef(data / "kobito.toml");
  ASSERT_TRUE(character) << character.error().message();
  const double kobito_mid_m = character->height_m / 2;
  auto window = window::LoadWindowSettings(data / "window.toml");
  ASSERT_TRUE(window) << window.error().message();

  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line)) last = line;
  const nlohmann::json state = nlohmann::json::parse(last);
  Scene s{tracking->camera,
          tr::Inverse(tr::ScriptedTruth(synthetic->motion, world->can_size_m, 0).T_table_camera),
          {Vec(state["can"]["p"]), Quat(state["can"]["q"])},
          world->can_size_m,
          {}};
  for (const auto& k : state["kobitos"]) s.kobitos.push_back({Vec(k["p"]), Quat(k["q"])});
  ASSERT_EQ(s.kobitos.size(), 3u);

  const cv::Mat img = cv::imread(shot, cv::IMREAD_COLOR);
  const cv::Mat cam = cv::imread(frame_png, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty());
  ASSERT_EQ(cam.size(), img.size());

  // Each Kobito's middle, projected, has Kobito pixels within 3 px.
  for (size_t k = 0; k < s.kobitos.size(); ++k) {
    const glm::dvec3 mid = s.kobitos[k] * glm::dvec3(0, kobito_mid_m, 0);
    ASSERT_FALSE(BehindTheCan(s, mid)) << "Kobito " << k << " is behind the can at 10 s";
    const cv::Point2d c = ProjectCv(s, {mid})[0];
    double nearest = INFINITY;
    for (int dy = -3; dy <= 3; ++dy)
      for (int dx = -3; dx <= 3; ++dx) {
        const cv::Point p(int(std::lround(c.x)) + dx, int(std::lround(c.y)) + dy);
        if (cv::Rect(0, 0, img.cols, img.rows).contains(p) && KobitoColoured(img.at<cv::Vec3b>(p)))
          nearest = std::min(nearest, std::hypot(p.x - c.x, p.y - c.y));
      }
    std::printf(
        "Kobito %zu at (%.3f, %.3f, %.3f) m -> (%.1f, %.1f) px: Kobito pixel %.1f px away\n", k,
        s.kobitos[k].p.x, s.kobitos[k].p.y, s.kobitos[k].p.z, c.x, c.y, nearest);
    EXPECT_LE(nearest, 3.0) << "no Kobito pixel within 3 px of Kobito " << k;
  }

  // Outside boxes around the Kobitos and the can that hold them and their shadows (the light
  // comes from nearly above), the image is the camera frame.
  cv::Mat cg(img.size(), CV_8U, cv::Scalar(0));
  for (const Pose& k : s.kobitos)
    cg(BoxInImage(s, k.p + glm::dvec3(-0.1, 0, -0.1), k.p + glm::dvec3(0.1, 0.1, 0.1))) = 255;
  const glm::dvec3 can = s.T_table_can.p;
  cg(BoxInImage(s, {can.x - 0.13, 0, can.z - 0.13}, {can.x + 0.13, can.y + 0.06, can.z + 0.13})) =
      255;
  double sum_sq = 0;
  size_t n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      if (cg.at<uint8_t>(y, x)) continue;
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      for (int ch = 0; ch < 3; ++ch) sum_sq += std::pow(p[ch] - double(cam.at<uint8_t>(y, x)), 2);
      n += 3;
    }
  const double mse = sum_sq / double(n);
  const double psnr = mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 99.0;
  const double outside = double(n / 3) / double(img.total());
  std::printf(
      "background: %.1f%% of the image outside the CG boxes, PSNR %.1f dB (99: identical)\n",
      100 * outside, psnr);
  EXPECT_GT(psnr, 35.0);
  EXPECT_GT(outside, 0.6) << "the CG boxes cover most of the image: the PSNR says little";

  // The table in each Kobito's core shadow (within 7 mm of the shadow of its axis; the body is
  // at least 2.4 cm thick) is darker than in the camera frame wherever the camera sees it: not
  // behind a Kobito (its own body, or another in front), and outside the can's shadow.
  const glm::dvec3 light = window->light_dir;
  const auto table = TableUnderPixels(s);
  for (size_t k = 0; k < s.kobitos.size(); ++k) {
    const glm::dvec3 a = s.kobitos[k] * glm::dvec3(0, 0.01, 0);
    const glm::dvec3 b = s.kobitos[k] * glm::dvec3(0, character->height_m - 0.01, 0);
    int darkened = 0, seen = 0, behind_kobitos = 0;
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        const glm::dvec3& p = table[size_t(y) * img.cols + x];
        if (!std::isfinite(p.x) || ToShadowOf(p, a, b, light) > 0.007 ||
            RayHitsCan(s, p, light, 10.0, 0.01))
          continue;
        if (KobitoColoured(img.at<cv::Vec3b>(y, x))) {
          ++behind_kobitos;
          continue;
        }
        ++seen;
        darkened += Grey(img.at<cv::Vec3b>(y, x)) < 0.8 * cam.at<uint8_t>(y, x);
      }
    std::printf(
        "Kobito %zu: %d of the %d visible table pixels in its shadow are darkened (%d "
        "behind Kobitos)\n",
        k, darkened, seen, behind_kobitos);
    EXPECT_GE(darkened, seen * 9 / 10) << "Kobito " << k << " casts no shadow";
    EXPECT_TRUE(seen >= 10 || behind_kobitos > seen)
        << "Kobito " << k << ": its shadow is missing, not hidden";
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kobito::runtime
