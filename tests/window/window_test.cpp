// The Kobito Window as a user sees it (issue 5 acceptance), on synthetic camera frames with
// ground truth, under Xvfb with Mesa llvmpipe: Kobitos register with OpenCV's projection
// (distortion included), the background is the camera frame, the can hides a Kobito behind it,
// and a Kobito's shadow darkens the table.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "kobito/tracking/projection.hpp"
#include "render_scene.hpp"

namespace kobito::window {
namespace {

namespace kt = kobito::tracking;

class RenderTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    window_ = new KobitoWindow(MakeWindow(D().settings));
    PinGlDriver();
  }
  static void TearDownTestSuite() { delete window_; }
  void SetUp() override {
    shot_ = FirstShot();
    kobitos_.AddFour(shot_.truth);
  }
  static KobitoWindow* window_;
  Shot shot_;
  Kobitos kobitos_;
};
KobitoWindow* RenderTest::window_ = nullptr;

TEST_F(RenderTest, KobitosRegisterWithOpenCvProjection) {
  const DrawStats stats = window_->Draw(SceneOf(shot_, kobitos_.draws));
  EXPECT_EQ(stats.kobitos_drawn, 4);
  ColorImage img;
  window_->ReadBack(img);
  for (size_t i = 0; i < kobitos_.draws.size(); ++i) {
    SCOPED_TRACE(i);
    // The silhouette's extent: projected mesh vertices against Kobito-coloured pixels near them.
    const auto px = ProjectCv(shot_.truth, KobitoVertices(kobitos_.draws[i].T_table_body));
    double lo_x = 1e9, lo_y = 1e9, hi_x = -1e9, hi_y = -1e9;
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const auto& p : px)
      x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x),
      y1 = std::max(y1, p.y);
    for (int y = std::max(0, int(y0) - 15); y < std::min(img.height_px, int(y1) + 16); ++y) {
      for (int x = std::max(0, int(x0) - 15); x < std::min(img.width_px, int(x1) + 16); ++x) {
        if (!KobitoColoured(img, x, y)) continue;
        lo_x = std::min(lo_x, double(x)), hi_x = std::max(hi_x, double(x));
        lo_y = std::min(lo_y, double(y)), hi_y = std::max(hi_y, double(y));
      }
    }
    const double err = std::max(
        {std::abs(lo_x - x0), std::abs(hi_x - x1), std::abs(lo_y - y0), std::abs(hi_y - y1)});
    std::printf(
        "kobito %zu: silhouette %.1f..%.1f x %.1f..%.1f px, drawn %.0f..%.0f x %.0f..%.0f, max "
        "edge error %.2f px\n",
        i, x0, x1, y0, y1, lo_x, hi_x, lo_y, hi_y, err);
    EXPECT_LT(err, 3.0);

    // The body's centre (the spine joint) projected by OpenCV has Kobito pixels within 3 px.
    const glm::dvec3 centre = kobitos_.draws[i].T_table_body * glm::dvec3(0, 0.04, 0);
    const cv::Point2d c = ProjectCv(shot_.truth, {centre})[0];
    bool found = false;
    for (int dy = -3; dy <= 3 && !found; ++dy)
      for (int dx = -3; dx <= 3 && !found; ++dx)
        found = dx * dx + dy * dy <= 9 &&
                KobitoColoured(img, int(std::lround(c.x)) + dx, int(std::lround(c.y)) + dy);
    EXPECT_TRUE(found) << "no Kobito pixel within 3 px of " << c;
  }
}

// Outside the CG (found by drawing the same scene over a white frame), the image is the frame.
TEST_F(RenderTest, BackgroundIsTheCameraFrameOutsideTheCg) {
  ColorImage img, over_white;
  window_->Draw(SceneOf(shot_, kobitos_.draws));
  window_->ReadBack(img);
  Shot white = shot_;
  std::fill(white.image.pixels.begin(), white.image.pixels.end(), uint8_t{255});
  window_->Draw(SceneOf(white, kobitos_.draws));
  window_->ReadBack(over_white);
  cv::Mat cg(img.height_px, img.width_px, CV_8U);
  for (int y = 0; y < img.height_px; ++y)
    for (int x = 0; x < img.width_px; ++x)
      cg.at<uint8_t>(y, x) = Grey(over_white, x, y) < 255 ? 255 : 0;
  cv::dilate(cg, cg, cv::Mat::ones(5, 5, CV_8U));
  double sum_sq = 0;
  size_t n = 0;
  for (int y = 0; y < img.height_px; ++y) {
    for (int x = 0; x < img.width_px; ++x) {
      if (cg.at<uint8_t>(y, x)) continue;
      const uint8_t* p = &img.bgr[(size_t(y) * img.width_px + x) * 3];
      for (int ch = 0; ch < 3; ++ch) sum_sq += std::pow(p[ch] - double(shot_.image.at(x, y)), 2);
      n += 3;
    }
  }
  const double mse = sum_sq / double(n);
  const double psnr = mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 99.0;
  std::printf(
      "background: %.1f%% of the image outside the CG, MSE %.4f, PSNR %.1f dB (99: identical)\n",
      100.0 * double(n / 3) / (img.width_px * img.height_px), mse, psnr);
  EXPECT_GT(psnr, 35.0);
  EXPECT_GT(n / 3, size_t(img.width_px * img.height_px * 0.8));
}

// A colour (BGR) frame is copied byte for byte where there is no CG, and a grey one after it too.
TEST_F(RenderTest, ColourAndGreyFramesAreCopiedExactly) {
  const kt::GrayImage& grey = shot_.image;
  std::vector<uint8_t> bgr;
  for (uint8_t g : grey.pixels)
    for (int v : {int(g), g / 2, 255 - g}) bgr.push_back(uint8_t(v));
  SceneView view = SceneOf(shot_, {}, /*can_present=*/false);
  view.frame = {grey.width, grey.height, 3, bgr};
  ColorImage img;
  window_->Draw(view);
  window_->ReadBack(img);
  EXPECT_TRUE(img.bgr == bgr);
  window_->Draw(SceneOf(shot_, {}, false));
  window_->ReadBack(img);
  for (size_t i = 0; i < grey.pixels.size(); ++i) {
    ASSERT_EQ(img.bgr[3 * i], grey.pixels[i]) << i;
    ASSERT_EQ(img.bgr[3 * i + 2], grey.pixels[i]) << i;
  }
}

TEST_F(RenderTest, ScreenshotIsTheDrawnImage) {
  window_->Draw(SceneOf(shot_, kobitos_.draws));
  const auto png = std::filesystem::path(testing::TempDir()) / "kobito_window.png";
  ASSERT_TRUE(window_->SaveScreenshot(png));
  ColorImage img;
  window_->ReadBack(img);
  const cv::Mat read = cv::imread(png.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(read.cols, img.width_px);
  ASSERT_EQ(read.rows, img.height_px);
  EXPECT_TRUE(std::equal(img.bgr.begin(), img.bgr.end(), read.data));
  EXPECT_FALSE(std::filesystem::exists(png.string() + ".partial"));

  auto bad = window_->SaveScreenshot("/nonexistent/dir/shot.png");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("/nonexistent/dir/shot.png"), std::string::npos)
      << bad.error().message();
}

// Seen from low over the table, a Kobito just behind the can is hidden by it; without the can's
// proxy the same Kobito shows.
TEST_F(RenderTest, CanHidesKobitoBehindIt) {
  kt::SceneTruth truth;
  truth.T_table_camera = kt::LookAt({0.0, 0.04, 0.55}, {0.0, 0.04, 0.0});
  truth.T_table_can = {{0.0, D().tracking.can_size_m / 2, 0.0}, {1, 0, 0, 0}};
  const Shot shot = Render(truth);
  Kobitos behind;
  behind.Add({0.0, 0.0, -0.1}, 0.0, 0);  // 6 cm behind the can's back face, facing the camera
  auto count = [&](bool can_present) {
    window_->Draw(SceneOf(shot, behind.draws, can_present));
    ColorImage img;
    window_->ReadBack(img);
    int n = 0;
    for (int y = 0; y < img.height_px; ++y)
      for (int x = 0; x < img.width_px; ++x) n += KobitoColoured(img, x, y);
    return n;
  };
  const int with_can = count(true), without_can = count(false);
  std::printf("Kobito behind the can: %d Kobito pixels with the can, %d without\n", with_can,
              without_can);
  EXPECT_EQ(with_can, 0);
  EXPECT_GT(without_can, 1000);
}

// With the light low from +x, a Kobito's shadow falls to its -x side: the table there gets darker
// than in the same frame without the Kobito; the +x side keeps its brightness.
TEST(RenderShadow, KobitoDarkensTheTableOnTheFarSideFromTheLight) {
  WindowSettings settings = D().settings;
  settings.light_dir = glm::normalize(glm::dvec3(1, 1, 0));
  KobitoWindow window = MakeWindow(settings);
  const Shot shot = FirstShot();
  Kobitos one;
  one.Add({0.15, 0.0, 0.2}, 0.0, 1);
  ColorImage lit, shadowed;
  window.Draw(SceneOf(shot, {}));
  window.ReadBack(lit);
  window.Draw(SceneOf(shot, one.draws));
  window.ReadBack(shadowed);
  // Patches 5x5 px around the table points 4 cm to either side of the feet.
  auto patch_ratio = [&](const glm::dvec3& p_table) {
    const cv::Point2d c = ProjectCv(shot.truth, {p_table})[0];
    double a = 0, b = 0;
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = -2; dx <= 2; ++dx) {
        const int x = int(std::lround(c.x)) + dx, y = int(std::lround(c.y)) + dy;
        EXPECT_FALSE(KobitoColoured(shadowed, x, y));
        a += Grey(shadowed, x, y), b += Grey(lit, x, y);
      }
    }
    return a / b;
  };
  const double far_side = patch_ratio({0.11, 0.0, 0.2}), near_side = patch_ratio({0.19, 0.0, 0.2});
  std::printf(
      "shadow: table 4 cm from the feet away from the light at %.2f of its brightness, towards it "
      "%.2f\n",
      far_side, near_side);
  EXPECT_LT(far_side, 0.75);
  EXPECT_GT(near_side, 0.98);
  PinGlDriver();
}

// A visible window (here on the virtual display) shows the image scaled into itself and still
// draws the camera-size image; PollEvents reports no close request.
TEST(RenderWindow, VisibleWindowDrawsTheSameImage) {
  WindowSettings settings = D().settings;
  settings.size_px = {640, 480};  // another aspect ratio than the camera's: letterboxed
  auto window = KobitoWindow::Create(settings, D().tracking.camera, D().model, D().table_m,
                                     Presentation::kVisible);
  ASSERT_TRUE(window) << window.error().message();
  const Shot shot = FirstShot();
  Kobitos one;
  one.Add({0.1, 0.0, 0.15}, 0.0, 2);
  EXPECT_EQ(window->Draw(SceneOf(shot, one.draws)).kobitos_drawn, 1);
  EXPECT_FALSE(window->PollEvents());
  ColorImage img;
  window->ReadBack(img);
  EXPECT_EQ(img.width_px, D().tracking.camera.width_px);
  EXPECT_EQ(img.height_px, D().tracking.camera.height_px);
  PinGlDriver();
}

// Fullscreen on a monitor that is not connected: a clear error naming it, no window.
TEST(RenderWindow, MissingMonitorIsAnError) {
  WindowSettings settings = D().settings;
  settings.fullscreen = true;
  settings.monitor = 7;
  auto window = KobitoWindow::Create(settings, D().tracking.camera, D().model, D().table_m,
                                     Presentation::kVisible);
  ASSERT_FALSE(window);
  EXPECT_NE(window.error().message().find("monitor 7 is not connected"), std::string::npos)
      << window.error().message();
}

// A Kobito with a NaN pose is skipped and counted, the others drawn.
TEST_F(RenderTest, NonFinitePoseIsSkipped) {
  kobitos_.draws[1].T_table_body.p.x = std::numeric_limits<double>::quiet_NaN();
  const DrawStats stats = window_->Draw(SceneOf(shot_, kobitos_.draws));
  EXPECT_EQ(stats.kobitos_drawn, 3);
  EXPECT_EQ(stats.kobitos_skipped, 1);
}

// Draw time at the camera's 1280x720 with four Kobitos (reported, not asserted: shared machine,
// software GL). Draw + ReadBack is what --screenshot pays; Draw alone is pipelined by the driver.
TEST_F(RenderTest, DrawTime) {
  using Clock = std::chrono::steady_clock;
  ColorImage img;
  std::vector<double> with_readback_ms, cpu_ms;
  for (int i = 0; i < 15; ++i) {
    const auto start = Clock::now();
    cpu_ms.push_back(window_->Draw(SceneOf(shot_, kobitos_.draws)).cpu_ms);
    window_->ReadBack(img);
    with_readback_ms.push_back(
        std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  std::sort(with_readback_ms.begin(), with_readback_ms.end());
  std::sort(cpu_ms.begin(), cpu_ms.end());
  std::printf(
      "draw %dx%d, 4 Kobitos: Draw+ReadBack median %.1f ms (min %.1f, max %.1f); Draw's own CPU "
      "time median %.2f ms\n",
      img.width_px, img.height_px, with_readback_ms[7], with_readback_ms.front(),
      with_readback_ms.back(), cpu_ms[7]);
  RecordProperty("draw_readback_median_ms", std::to_string(with_readback_ms[7]));
}

}  // namespace
}  // namespace kobito::window
