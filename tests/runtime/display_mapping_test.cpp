// The display calibration on the screen (issue 7, item 4): a bright dot at a known camera pixel
// lands where each rotation, mirroring and mapping puts it, within 1 px of the screen read back
// from the window; the pointer's inverse of the same mapping gives the dot's camera pixel back.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "kobito/runtime/installation.hpp"
#include "pointer.hpp"
#include "render_scene.hpp"

namespace kobito::runtime {
namespace {

using Fill = DisplayMapping::Fill;

constexpr glm::ivec2 kScreen(1000, 800);  // another aspect than the camera's 1280x720
constexpr glm::dvec2 kDot(500, 300);      // camera pixel, off the image's centre

// Where a camera pixel must be seen, worked out by hand: turned clockwise, mirrored, then fit or
// fill the screen (continuous screen positions, (0, 0) the top-left corner).
glm::dvec2 Expected(const DisplayMapping& m, glm::dvec2 px, glm::ivec2 image) {
  const double w = image.x, h = image.y;
  if (m.fill == Fill::kHomography) {
    const glm::dvec3 s = m.screen_from_image * glm::dvec3(px, 1.0);
    return glm::dvec2(s) / s.z + 0.5;
  }
  const glm::dvec2 e = px + 0.5;
  glm::dvec2 q = e, size(w, h);
  if (m.rotation_deg == 90) q = {h - e.y, e.x}, size = {h, w};
  if (m.rotation_deg == 180) q = {w - e.x, h - e.y};
  if (m.rotation_deg == 270) q = {e.y, w - e.x}, size = {h, w};
  if (m.mirror == DisplayMapping::Mirror::kHorizontal) q.x = size.x - q.x;
  if (m.mirror == DisplayMapping::Mirror::kVertical) q.y = size.y - q.y;
  const glm::dvec2 fb(kScreen);
  if (m.fill == Fill::kFit) {
    const double s = std::min(fb.x / size.x, fb.y / size.y);
    const glm::ivec2 box(int(size.x * s), int(size.y * s));
    const glm::ivec2 origin = (kScreen - box) / 2;
    return glm::dvec2(origin) + q * glm::dvec2(box) / size;
  }
  const double s = std::max(fb.x / size.x, fb.y / size.y);
  return (fb - size * s) / 2.0 + q * s;
}

// The intensity-weighted centre of the bright pixels (continuous positions).
std::optional<glm::dvec2> BrightCentre(const window::ColorImage& img) {
  glm::dvec2 sum(0.0);
  double weight = 0;
  for (int y = 0; y < img.height_px; ++y) {
    for (int x = 0; x < img.width_px; ++x) {
      const double g = Grey(img, x, y);
      if (g < 20) continue;
      sum += g * glm::dvec2(x + 0.5, y + 0.5);
      weight += g;
    }
  }
  if (weight == 0) return std::nullopt;
  return sum / weight;
}

struct Case {
  std::string name;
  DisplayMapping mapping;
};

std::vector<Case> Cases() {
  std::vector<Case> cases;
  for (int deg : {0, 90, 180, 270}) {
    for (Fill fill : {Fill::kFit, Fill::kCrop}) {
      DisplayMapping m;
      m.fill = fill, m.rotation_deg = deg;
      cases.push_back({fmt::format("{} {} deg", fill == Fill::kFit ? "fit" : "crop", deg), m});
    }
  }
  for (bool x : {true, false}) {
    for (int deg : {0, 90}) {
      DisplayMapping m;
      m.rotation_deg = deg;
      m.mirror = x ? DisplayMapping::Mirror::kHorizontal : DisplayMapping::Mirror::kVertical;
      cases.push_back({fmt::format("fit {} deg mirrored {}", deg, x ? "x" : "y"), m});
    }
  }
  DisplayMapping h;
  h.fill = Fill::kHomography;
  // Columns of the row-major [[0.6, 0.05, 40], [-0.03, 0.7, 60], [1e-4, 5e-5, 1]].
  h.screen_from_image = glm::dmat3(0.6, -0.03, 1e-4, 0.05, 0.7, 5e-5, 40, 60, 1);
  cases.push_back({"homography", h});
  return cases;
}

TEST(DisplayMapping, ACameraPixelLandsWhereTheMappingPutsIt) {
  const glm::ivec2 image(window::D().tracking.camera.width_px,
                         window::D().tracking.camera.height_px);
  tracking::GrayImage frame{image.x, image.y,
                            std::vector<std::uint8_t>(size_t(image.x) * image.y, 0)};
  for (int y = -2; y <= 2; ++y) {
    for (int x = -2; x <= 2; ++x)
      frame.pixels[size_t(kDot.y + y) * image.x + size_t(kDot.x + x)] = 255;
  }
  window::SceneView scene;
  scene.frame = window::View(frame);
  scene.can_present = false;
  double worst_px = 0, worst_back_px = 0;
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    window::WindowSettings settings = window::D().settings;
    settings.size_px = kScreen;
    settings.display = c.mapping;
    window::KobitoWindow window = MakeWindow(settings);
    window::PinGlDriver();
    window.Draw(scene);
    window::ColorImage screen;
    window.ReadBackScreen(screen);
    ASSERT_EQ(screen.width_px, kScreen.x);
    ASSERT_EQ(screen.height_px, kScreen.y);
    const auto seen = BrightCentre(screen);
    ASSERT_TRUE(seen);
    const glm::dvec2 want = Expected(c.mapping, kDot, image);
    EXPECT_NEAR(seen->x, want.x, 1.0);
    EXPECT_NEAR(seen->y, want.y, 1.0);
    worst_px = std::max(worst_px, glm::length(*seen - want));
    // The pointer over the dot's image on the screen points at the dot.
    const auto back =
        window::ImagePixelAt(window::ScreenFromImage(c.mapping, image, kScreen), image, *seen);
    ASSERT_TRUE(back);
    EXPECT_NEAR(back->x, kDot.x, 1.0);
    EXPECT_NEAR(back->y, kDot.y, 1.0);
    worst_back_px = std::max(worst_back_px, glm::length(*back - kDot));
    // The drawn image (screenshots) is the camera's, whatever the mapping.
    window::ColorImage drawn;
    window.ReadBack(drawn);
    EXPECT_EQ(Grey(drawn, int(kDot.x), int(kDot.y)), 255);
  }
  std::printf("dot on screen: worst %.3f px off; pointer back to the camera image: worst %.3f px\n",
              worst_px, worst_back_px);
}

TEST(DisplayMapping, ApplyDisplayTakesTheSiteFilesTable) {
  DisplayCalibration d;
  d.monitor = 1, d.fullscreen = true, d.mapping.rotation_deg = 270;
  d.mapping.mirror = DisplayMapping::Mirror::kVertical;
  d.mapping.fill = Fill::kCrop;
  window::WindowSettings s;
  ApplyDisplay(d, s);
  EXPECT_EQ(s.monitor, 1);
  EXPECT_TRUE(s.fullscreen);
  EXPECT_EQ(s.display.fill, Fill::kCrop);
  EXPECT_EQ(s.display.rotation_deg, 270);
  EXPECT_EQ(s.display.mirror, DisplayMapping::Mirror::kVertical);
  d.mapping.fill = Fill::kHomography;
  d.mapping.screen_from_image = glm::dmat3(2, 0, 0, 0, 3, 0, 10, 20, 1);  // columns
  ApplyDisplay(d, s);
  const glm::dvec3 p = s.display.screen_from_image * glm::dvec3(5, 7, 1);
  EXPECT_EQ(glm::dvec2(p), glm::dvec2(20, 41));
  // No site file: window.toml's letterbox, the default.
  EXPECT_EQ(window::WindowSettings{}.display.fill, Fill::kFit);
}

}  // namespace
}  // namespace kobito::runtime
