// The calibration guide over the camera frame (`kobito calibrate camera`, docs/calibration.md) as
// the technician sees it, in a hidden window without a Kobito model, as the command opens it:
// each image region shaded from the missing colour to the covered one with the frame showing
// through, this frame's board points, the text panel and the capture flash.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "render_scene.hpp"

namespace kobito::window {
namespace {

constexpr int kCols = 4, kRows = 3;

// The camera frame: vertical stripes 32 px wide, dark and light, so the shading's blend with the
// frame shows in both.
std::uint8_t FrameGrey(int x) { return (x / 32) % 2 ? 200 : 40; }

struct GuideScene {
  CameraModel camera = D().tracking.camera;
  tracking::GrayImage frame;
  std::vector<GuideRegion> regions;
  std::vector<glm::dvec2> points{{700.5, 100.25}};
  std::vector<std::string> lines{"captured view 7 (48 points, sharpness 612)",
                                 "still needed: image regions: top right, middle right"};

  GuideScene() {
    frame.width = camera.width_px, frame.height = camera.height_px;
    frame.pixels.resize(size_t(frame.width) * frame.height);
    for (int y = 0; y < frame.height; ++y)
      for (int x = 0; x < frame.width; ++x)
        frame.pixels[size_t(y) * frame.width + x] = FrameGrey(x);
    // Views captured on the left half only.
    const glm::dvec2 step(double(camera.width_px) / kCols, double(camera.height_px) / kRows);
    for (int row = 0; row < kRows; ++row)
      for (int col = 0; col < kCols; ++col)
        regions.push_back({step * glm::dvec2(col, row), step * glm::dvec2(col + 1, row + 1),
                           col < kCols / 2 ? 1.0 : 0.0});
  }
  glm::ivec2 Centre(int col, int row) const {
    return {int((col + 0.5) * camera.width_px / kCols),
            int((row + 0.5) * camera.height_px / kRows)};
  }
};

// The 8-bit R, G, B of a pixel.
glm::dvec3 Rgb(const ColorImage& img, int x, int y) {
  const std::uint8_t* p = &img.bgr[(size_t(y) * img.width_px + x) * 3];
  return {p[2], p[1], p[0]};
}
// The frame's grey under `srgb` at the settings' opacity.
glm::dvec3 Shaded(int x, const glm::dvec3& srgb) {
  const double a = D().settings.guide_shade;
  return glm::dvec3(FrameGrey(x)) * (1 - a) + srgb * 255.0 * a;
}
double Off(const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 d = glm::abs(a - b);
  return std::max({d.x, d.y, d.z});
}

class GuideOverlayTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto w = KobitoWindow::Create(D().settings, D().tracking.camera, animation::Model{},
                                  glm::dvec2(1.0), Presentation::kHidden);
    ASSERT_TRUE(w) << w.error().message();
    window_ = new KobitoWindow(std::move(*w));
    PinGlDriver();
  }
  static void TearDownTestSuite() { delete window_; }

  // Draws a few frames (ImGui sizes a new panel on its first) and reads the last back.
  ColorImage Draw(const GuideScene& s, bool flash) {
    const GuideView guide{
        .regions = s.regions, .points_px = s.points, .lines = s.lines, .flash = flash};
    SceneView scene;
    scene.frame = View(s.frame);
    scene.can_present = false;
    scene.overlay.guide = &guide;
    for (int i = 0; i < 3; ++i) window_->Draw(scene);
    ColorImage img;
    window_->ReadBack(img);
    return img;
  }
  static KobitoWindow* window_;
};
KobitoWindow* GuideOverlayTest::window_ = nullptr;

TEST_F(GuideOverlayTest, RegionsAreShadedByCoverageOverTheFrame) {
  const GuideScene s;
  const ColorImage img = Draw(s, false);
  ASSERT_EQ(img.width_px, s.camera.width_px);
  for (int row = 0; row < kRows; ++row)
    for (int col = 0; col < kCols; ++col) {
      const glm::dvec3 colour =
          col < kCols / 2 ? D().settings.guide_covered_colour : D().settings.guide_missing_colour;
      // A dark and a light stripe of the frame under the same shading.
      for (const int dx : {0, 32}) {
        const glm::ivec2 c = s.Centre(col, row) + glm::ivec2(dx, 0);
        EXPECT_LE(Off(Rgb(img, c.x, c.y), Shaded(c.x, colour)), 6)
            << "region " << col << ", " << row << " at " << c.x << ", " << c.y << ": "
            << Rgb(img, c.x, c.y).x << " " << Rgb(img, c.x, c.y).y << " " << Rgb(img, c.x, c.y).z;
      }
    }
  // This frame's board point, in the tag colour.
  EXPECT_LE(Off(Rgb(img, 701, 100), D().settings.tag_colour * 255.0), 30);
  // No capture, no border: the image's edge is only shaded.
  const int h = img.height_px;
  EXPECT_LE(Off(Rgb(img, 20, h / 2 + 5), Shaded(20, D().settings.guide_covered_colour)), 6);
}

TEST_F(GuideOverlayTest, TheTextPanelIsDrawnBottomLeft) {
  const GuideScene s;
  const ColorImage img = Draw(s, false);
  // The panel covers the image there: its dark background and its light text.
  int dark = 0, light = 0;
  const int h = img.height_px;
  for (int y = h - 60; y < h - 12; ++y)
    for (int x = 12; x < 300; ++x) {
      const glm::dvec3 c = Rgb(img, x, y);
      if (Off(c, Shaded(x, D().settings.guide_covered_colour)) <= 20) continue;
      (std::min({c.x, c.y, c.z}) >= 180 ? light : dark) += 1;
    }
  EXPECT_GT(light, 200);  // text
  EXPECT_GT(dark, 2000);  // background
  // Outside the panel (above it), the shaded frame.
  EXPECT_LE(Off(Rgb(img, 150, h - 150), Shaded(150, D().settings.guide_covered_colour)), 6);
}

TEST_F(GuideOverlayTest, ACaptureFlashesABorderInTheCoveredColour) {
  const GuideScene s;
  const ColorImage img = Draw(s, true);
  const int w = img.width_px, h = img.height_px;
  for (const glm::ivec2 p : {glm::ivec2(2, h / 2 + 5), glm::ivec2(w - 3, h / 2 + 5),
                             glm::ivec2(w / 2 + 5, 2), glm::ivec2(w / 2 + 5, h - 3)})
    EXPECT_LE(Off(Rgb(img, p.x, p.y), D().settings.guide_covered_colour * 255.0), 10)
        << p.x << ", " << p.y;
}

}  // namespace
}  // namespace kobito::window
