// Mouse picking without a window: the letterbox mapping from framebuffer to image pixels, and
// the undistorted ray through an image pixel onto the table, against OpenCV's projection.
#include "pointer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <opencv2/calib3d.hpp>
#include <random>

#include "../opencv_projection.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/tracking/projection.hpp"
#include "kobito/tracking/synthetic_scene.hpp"

namespace kobito::window {
namespace {

namespace kt = kobito::tracking;

TEST(Letterbox, FitsTheImageBetweenBars) {
  const glm::ivec2 image(1280, 720);
  struct Case {
    glm::ivec2 framebuffer, origin, size;
  };
  for (const Case& c : {Case{{1280, 720}, {0, 0}, {1280, 720}},      // exact
                        Case{{640, 480}, {0, 60}, {640, 360}},       // bars above and below
                        Case{{1920, 800}, {249, 0}, {1422, 800}},    // bars left and right
                        Case{{1001, 450}, {100, 0}, {800, 450}}}) {  // odd width
    SCOPED_TRACE(testing::Message() << c.framebuffer.x << "x" << c.framebuffer.y);
    const Letterbox box = FitImage(image, c.framebuffer);
    EXPECT_EQ(box.origin_px, c.origin);
    EXPECT_EQ(box.size_px, c.size);
  }
}

TEST(Letterbox, FramebufferPositionsMapToImagePixels) {
  const glm::ivec2 image(1280, 720);
  auto at = [&](glm::ivec2 framebuffer, glm::dvec2 pos) {
    return ImagePixelAt(ScreenFromImage({}, image, framebuffer), image, pos);
  };
  // 640x480: half scale, 60 px bars above and below.
  auto p = at({640, 480}, {320, 240});  // the framebuffer's centre is the image's
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 639.5, 1e-9);
  EXPECT_NEAR(p->y, 359.5, 1e-9);
  p = at({640, 480}, {0.25, 60.25});  // the top-left image pixel's centre
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 0.0, 1e-9);
  EXPECT_NEAR(p->y, 0.0, 1e-9);
  p = at({640, 480}, {639.75, 419.75});  // the bottom-right one's
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 1279.0, 1e-9);
  EXPECT_NEAR(p->y, 719.0, 1e-9);
  EXPECT_FALSE(at({640, 480}, {320, 59.9}));   // top bar
  EXPECT_FALSE(at({640, 480}, {320, 420.1}));  // bottom bar
  // 1920x800: scale 800/720, bars of 249 px left and right.
  p = at({1920, 800}, {249 + 1422 * 0.25, 400});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 1280 * 0.25 - 0.5, 1e-9);
  EXPECT_NEAR(p->y, 359.5, 1e-9);
  EXPECT_FALSE(at({1920, 800}, {248.9, 400}));
  EXPECT_FALSE(at({1920, 800}, {249 + 1422.1, 400}));
  // Same size: framebuffer pixel centres are image pixel centres.
  p = at({1280, 720}, {100.5, 200.5});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 100.0, 1e-9);
  EXPECT_NEAR(p->y, 200.0, 1e-9);
  EXPECT_FALSE(at({0, 0}, {1, 1}));  // a minimised window
}

struct Scene {
  CameraModel camera;
  Pose T_camera_table;
};

Scene DefaultScene() {
  const auto dir = DefaultDataDir() / "tracking";
  auto camera = kt::LoadCameraModel(dir / "camera.toml");
  EXPECT_TRUE(camera) << camera.error().message();
  auto scene = LoadSyntheticSceneDef(dir / "synthetic.toml");
  EXPECT_TRUE(scene) << scene.error().message();
  const kt::SceneTruth truth = kt::ScriptedTruth(scene->motion, 0.08, 0);
  return {*camera, kt::Inverse(truth.T_table_camera)};
}

cv::Point2d ProjectCv(const Scene& s, const glm::dvec3& p_table) {
  return test_support::ProjectWithOpenCv(s.camera, s.T_camera_table, {p_table})[0];
}

// Table points anywhere in the image, corners included where the distortion is strongest, come
// back from their OpenCV pixel to within a micrometre (the requirement is 0.5 mm).
TEST(PointerRay, OpenCvPixelOfATablePointComesBackToIt) {
  const Scene s = DefaultScene();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  int tested = 0;
  double worst_m = 0;
  for (int i = 0; i < 4000 && tested < 500; ++i) {
    const glm::dvec3 p(u(rng), 0.0, u(rng));
    // Only points the camera sees: far off its axis the distortion polynomial folds back and
    // OpenCV projects points from behind the field into the image (r = 1.2 is past the image's
    // corners, r = 0.83, and short of the fold near 1.6).
    const glm::dvec3 p_camera = s.T_camera_table * p;
    if (p_camera.z < 0.05 || std::hypot(p_camera.x, p_camera.y) > 1.2 * p_camera.z) continue;
    const cv::Point2d px = ProjectCv(s, p);
    if (px.x < 0 || px.y < 0 || px.x > s.camera.width_px - 1 || px.y > s.camera.height_px - 1)
      continue;
    const auto back = TableUnderPixel(s.camera, s.T_camera_table, {px.x, px.y});
    ASSERT_TRUE(back) << px;
    EXPECT_NEAR(back->y, 0.0, 1e-12);
    worst_m = std::max(worst_m, glm::distance(*back, p));
    ++tested;
  }
  std::printf("pointer ray: %d table points, worst round trip %.2g mm\n", tested, worst_m * 1e3);
  EXPECT_GT(tested, 200);
  EXPECT_LT(worst_m, 0.5e-3);
  EXPECT_LT(worst_m, 1e-6);
}

// Through every display mapping, the screen position the window draws a table point's pixel at
// comes back through the pointer's inverse to that table point.
TEST(PointerRay, EveryDisplayMappingRoundTripsToTheTable) {
  const Scene s = DefaultScene();
  const glm::ivec2 image(s.camera.width_px, s.camera.height_px);
  std::vector<DisplayMapping> mappings;
  for (int deg : {0, 90, 180, 270}) {
    for (auto fill : {DisplayMapping::Fill::kFit, DisplayMapping::Fill::kCrop}) {
      for (auto mirror : {DisplayMapping::Mirror::kNone, DisplayMapping::Mirror::kHorizontal,
                          DisplayMapping::Mirror::kVertical})
        mappings.push_back({.fill = fill, .rotation_deg = deg, .mirror = mirror});
    }
  }
  mappings.push_back(
      {.fill = DisplayMapping::Fill::kHomography,
       .screen_from_image = glm::dmat3(0.6, -0.03, 1e-4, 0.05, 0.7, 5e-5, 40, 60, 1)});
  double worst_px = 0, worst_m = 0;
  int tested = 0;
  for (const DisplayMapping& m : mappings) {
    const glm::dmat3 M = ScreenFromImage(m, image, {1000, 800});
    for (double y = 40; y < image.y; y += 160) {
      for (double x = 40; x < image.x; x += 160) {
        const glm::dvec2 screen = ScreenPosOf(M, {x, y});
        if (screen.x < 0 || screen.y < 0 || screen.x >= 1000 || screen.y >= 800) continue;  // cut
        const auto px = ImagePixelAt(M, image, screen);
        ASSERT_TRUE(px) << m.rotation_deg << " " << x << " " << y;
        worst_px = std::max(worst_px, glm::distance(*px, glm::dvec2(x, y)));
        const auto table = TableUnderPixel(s.camera, s.T_camera_table, *px);
        const auto want = TableUnderPixel(s.camera, s.T_camera_table, {x, y});
        if (!want) continue;
        ASSERT_TRUE(table);
        worst_m = std::max(worst_m, glm::distance(*table, *want));
        ++tested;
      }
    }
  }
  std::printf("display mappings: %d points, worst %.2g px, %.2g mm\n", tested, worst_px,
              worst_m * 1e3);
  EXPECT_GT(tested, 500);
  EXPECT_LT(worst_px, 1e-6);
  EXPECT_LT(worst_m, 1e-6);
}

TEST(PointerRay, MissesAreNone) {
  const Scene s = DefaultScene();
  // Looking level: the image's top row sees above the horizon.
  Pose level = kt::Inverse(kt::LookAt({0.0, 0.3, 1.0}, {0.0, 0.3, 0.0}));
  EXPECT_FALSE(TableUnderPixel(s.camera, level, {640, 10}));
  EXPECT_TRUE(TableUnderPixel(s.camera, level, {640, 710}));
  EXPECT_FALSE(TableUnderPixel(s.camera, s.T_camera_table, {NAN, 100}));
  Pose broken = s.T_camera_table;
  broken.p.x = NAN;
  EXPECT_FALSE(TableUnderPixel(s.camera, broken, {640, 360}));
}

}  // namespace
}  // namespace kobito::window
