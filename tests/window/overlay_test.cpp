// The Kobito Window's debug overlay as a user sees it, under Xvfb with Mesa llvmpipe: off, it
// changes no pixel; each layer draws where OpenCV's projection says its objects are; bad data is
// skipped; steady-state frames allocate nothing. And the pointer of a visible window lands on
// the table point under the cursor.
#include <gtest/gtest.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <glm/geometric.hpp>
#include <limits>
#include <new>

#include "kobito/config/data_dir.hpp"
#include "kobito/tracking/projection.hpp"
#include "render_scene.hpp"
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

// Counts heap allocations, C++ ones and Dear ImGui's (which go through its own allocator), to
// check that steady-state overlay frames make none.
static std::size_t g_allocations = 0;
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++g_allocations;
  return std::malloc(n ? n : 1);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
static const bool g_counting_imgui = [] {
  ImGui::SetAllocatorFunctions(
      [](size_t n, void*) {
        ++g_allocations;
        return std::malloc(n);
      },
      [](void* p, void*) { std::free(p); });
  return true;
}();

namespace kobito::window {
namespace {

namespace kt = kobito::tracking;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The image pixel has the sRGB colour within `tolerance` per 8-bit channel.
bool HasColour(const ColorImage& img, int x, int y, const glm::dvec3& srgb, int tolerance = 60) {
  if (x < 0 || y < 0 || x >= img.width_px || y >= img.height_px) return false;
  const uint8_t* p = &img.bgr[(size_t(y) * img.width_px + x) * 3];
  const glm::dvec3 rgb(p[2], p[1], p[0]);
  const glm::dvec3 d = glm::abs(rgb - srgb * 255.0);
  return std::max({d.x, d.y, d.z}) <= tolerance;
}
// Some pixel within `radius` px (Euclidean) of `px` has the colour.
bool ColourNear(const ColorImage& img, cv::Point2d px, double radius, const glm::dvec3& srgb) {
  const int r = int(std::ceil(radius));
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const int x = int(std::lround(px.x)) + dx, y = int(std::lround(px.y)) + dy;
      if (std::hypot(x - px.x, y - px.y) <= radius && HasColour(img, x, y, srgb)) return true;
    }
  }
  return false;
}
bool Differs(const ColorImage& a, const ColorImage& b, int x, int y) {
  const size_t i = (size_t(y) * a.width_px + x) * 3;
  return a.bgr[i] != b.bgr[i] || a.bgr[i + 1] != b.bgr[i + 1] || a.bgr[i + 2] != b.bgr[i + 2];
}

struct Box {
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  void Add(cv::Point2d p) {
    x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
  }
  bool Contains(int x, int y, double margin) const {
    return x >= x0 - margin && x <= x1 + margin && y >= y0 - margin && y <= y1 + margin;
  }
};

const glm::dvec3 kAxisColours[] = {{1.0, 40 / 255.0, 40 / 255.0},
                                   {40 / 255.0, 230 / 255.0, 40 / 255.0},
                                   {50 / 255.0, 90 / 255.0, 1.0}};

class OverlayTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    window_ = new KobitoWindow(MakeWindow(D().settings));
    PinGlDriver();
  }
  static void TearDownTestSuite() { delete window_; }
  void SetUp() override {
    window_->SetOverlay({});
    shot_ = FirstShot();
    kobitos_.AddFour(shot_.truth);
    // "Detections": the table's tags projected by OpenCV, those wholly inside the image.
    for (const TagPlacement& tag : D().tracking.table.tags) {
      std::vector<glm::dvec3> corners;
      for (const glm::dvec3& c : kt::TagCornersInTag(tag.size_m))
        corners.push_back(tag.T_object_tag * c);
      const auto px = ProjectCv(shot_.truth, corners);
      TagOutline outline{tag.id, {}};
      bool inside = true;
      for (size_t k = 0; k < 4; ++k) {
        outline.corners_px[k] = {px[k].x, px[k].y};
        inside = inside && px[k].x > 5 && px[k].y > 5 &&
                 px[k].x < D().tracking.camera.width_px - 5 &&
                 px[k].y < D().tracking.camera.height_px - 5;
      }
      if (inside) tags_.push_back(outline);
    }
    ASSERT_GE(tags_.size(), 4u);
    for (size_t i = 0; i < 3; ++i) labels_.push_back({"normal", "walk", "walk", k_});
  }
  SceneView Scene() const {
    SceneView view = SceneOf(shot_, kobitos_.draws);
    view.overlay = {tags_, labels_, timing_};
    return view;
  }
  ColorImage DrawAndRead(const SceneView& view, int frames = 1) const {
    for (int i = 0; i < frames; ++i) window_->Draw(view);
    ColorImage img;
    window_->ReadBack(img);
    return img;
  }
  ColorImage Plain() const { return DrawAndRead(SceneOf(shot_, kobitos_.draws)); }

  static KobitoWindow* window_;
  Shot shot_;
  Kobitos kobitos_;
  std::vector<TagOutline> tags_;
  const std::array<double, 4> k_{0.12, -0.5, 0.0, 0.25};
  std::vector<KobitoLabel> labels_;  // for the first three Kobitos only
  std::vector<StageTime> timing_{{"detect", 3.2}, {"sim", 1.1}, {"draw", 21.5}, {"latency", 31.0}};
};
KobitoWindow* OverlayTest::window_ = nullptr;

constexpr OverlayToggles kAllOn{true, true, true, true, true, true};

TEST_F(OverlayTest, OffByDefaultAndOffChangesNoPixel) {
  EXPECT_EQ(MakeWindow(D().settings).Overlay(), OverlayToggles{});
  const ColorImage plain = Plain();
  EXPECT_TRUE(DrawAndRead(Scene()).bgr == plain.bgr) << "overlay data with every layer off";
  window_->SetOverlay(kAllOn);
  EXPECT_FALSE(DrawAndRead(Scene()).bgr == plain.bgr);
  window_->SetOverlay({});
  EXPECT_TRUE(DrawAndRead(Scene()).bgr == plain.bgr) << "after switching the overlay off again";
}

TEST_F(OverlayTest, TagOutlinesPassThroughTheCorners) {
  const ColorImage plain = Plain();
  window_->SetOverlay({.tags = true});
  const ColorImage img = DrawAndRead(Scene());
  std::vector<Box> boxes;
  for (const TagOutline& tag : tags_) {
    Box box;
    for (const glm::dvec2& c : tag.corners_px) {
      EXPECT_TRUE(ColourNear(img, {c.x, c.y}, 1.0, D().settings.tag_colour))
          << "tag " << tag.id << ": no outline pixel within 1 px of " << c.x << ", " << c.y;
      box.Add({c.x, c.y});
    }
    boxes.push_back(box);
  }
  // Nothing else changed: every changed pixel is on a tag's outline or id, inside its box grown
  // by the line's mitred corners (up to 4 px at a tag's 30 degree corners seen obliquely).
  int changed = 0, stray = 0;
  for (int y = 0; y < img.height_px; ++y) {
    for (int x = 0; x < img.width_px; ++x) {
      if (!Differs(img, plain, x, y)) continue;
      ++changed;
      stray += std::none_of(boxes.begin(), boxes.end(),
                            [&](const Box& b) { return b.Contains(x, y, 5.0); });
    }
  }
  std::printf("tag outlines: %zu tags, %d pixels changed, %d outside the tags' boxes\n",
              tags_.size(), changed, stray);
  EXPECT_GT(changed, 100);
  EXPECT_EQ(stray, 0);
}

// The axes start at the table's and the can's origins as OpenCV projects them, and each axis
// passes, in its colour, through OpenCV's projection of a point along it: they bend with the lens.
TEST_F(OverlayTest, AxesRegisterWithOpenCvProjection) {
  window_->SetOverlay({.axes = true});
  const ColorImage img = DrawAndRead(Scene());
  const Pose T_table_can = shot_.truth.T_table_can;
  for (const auto& [name, T_table_x, length_m] :
       {std::tuple{"table", Pose{}, D().settings.table_axis_m},
        std::tuple{"can", T_table_can, D().settings.can_axis_m}}) {
    SCOPED_TRACE(name);
    const cv::Point2d origin = ProjectCv(shot_.truth, {T_table_x.p})[0];
    EXPECT_TRUE(std::any_of(std::begin(kAxisColours), std::end(kAxisColours),
                            [&](const glm::dvec3& c) { return ColourNear(img, origin, 2.0, c); }))
        << "no axis pixel within 2 px of the origin " << origin;
    for (int i = 0; i < 3; ++i) {
      glm::dvec3 along(0.0);
      along[i] = 0.7 * length_m;
      const cv::Point2d p = ProjectCv(shot_.truth, {T_table_x * along})[0];
      EXPECT_TRUE(ColourNear(img, p, 2.0, kAxisColours[i]))
          << "axis "
          << "xyz"[i] << ": no pixel of its colour within 2 px of " << p;
    }
  }
}

// Each Kobito's hulls, projected by OpenCV, bound the wireframe pixels drawn for it.
TEST_F(OverlayTest, CollisionShapesAroundEachKobito) {
  auto character = LoadCharacterDef(DefaultDataDir() / "kobito.toml");
  ASSERT_TRUE(character) << character.error().message();
  window_->SetCollisionShapes(*character);
  const ColorImage plain = Plain();
  window_->SetOverlay({.shapes = true});
  const ColorImage img = DrawAndRead(Scene());
  std::vector<Box> boxes;
  for (const KobitoDraw& k : kobitos_.draws) {
    std::vector<glm::dvec3> points;
    for (const ConvexShapeDef* s : {&character->floor_contact, &character->can_contact})
      for (const glm::dvec3& p : s->points_m) points.push_back(k.T_table_body * p);
    Box box;
    for (const cv::Point2d& p : ProjectCv(shot_.truth, points)) box.Add(p);
    boxes.push_back(box);
  }
  int stray = 0;
  std::vector<int> wire(boxes.size(), 0);
  for (int y = 0; y < img.height_px; ++y) {
    for (int x = 0; x < img.width_px; ++x) {
      if (!Differs(img, plain, x, y)) continue;
      bool near_one = false;
      for (size_t i = 0; i < boxes.size(); ++i) {
        if (!boxes[i].Contains(x, y, 3.0)) continue;
        near_one = true;
        wire[i] += HasColour(img, x, y, D().settings.floor_shape_colour) ||
                   HasColour(img, x, y, D().settings.can_shape_colour);
      }
      stray += !near_one;
    }
  }
  for (size_t i = 0; i < boxes.size(); ++i) {
    std::printf("kobito %zu: %d wireframe pixels in its hulls' box %.0f..%.0f x %.0f..%.0f\n", i,
                wire[i], boxes[i].x0, boxes[i].x1, boxes[i].y0, boxes[i].y1);
    EXPECT_GT(wire[i], 40) << "kobito " << i;
  }
  EXPECT_EQ(stray, 0) << "changed pixels more than 3 px outside every Kobito's hulls";
}

// A label (white text on a dark box) above each of the first three Kobitos; the fourth, without
// label data, has none.
TEST_F(OverlayTest, LabelsAboveTheKobitos) {
  const ColorImage plain = Plain();
  window_->SetOverlay({.labels = true});
  const ColorImage img = DrawAndRead(Scene());
  double head_m = 0;
  for (const glm::dvec3& v : KobitoVertices({})) head_m = std::max(head_m, v.y);
  for (size_t i = 0; i < kobitos_.draws.size(); ++i) {
    const cv::Point2d head =
        ProjectCv(shot_.truth, {kobitos_.draws[i].T_table_body * glm::dvec3(0, head_m, 0)})[0];
    int text = 0, changed = 0;
    for (int y = int(head.y) - 50; y <= int(head.y); ++y) {
      for (int x = int(head.x) - 120; x <= int(head.x) + 120; ++x) {
        if (x < 0 || y < 0 || x >= img.width_px || y >= img.height_px) continue;
        changed += Differs(img, plain, x, y);
        text += Differs(img, plain, x, y) && HasColour(img, x, y, {1, 1, 1}, 40);
      }
    }
    std::printf("kobito %zu: label area above (%.0f, %.0f): %d pixels changed, %d text pixels\n", i,
                head.x, head.y, changed, text);
    if (i < labels_.size()) {
      EXPECT_GT(text, 60) << "kobito " << i;
    } else {
      EXPECT_EQ(changed, 0) << "kobito " << i << " has no label data";
    }
  }
}

// The timing window at the top right and the panel at the top left hold text. ImGui lays a new
// window out unseen in its first frame, so two frames are drawn.
TEST_F(OverlayTest, TimingAndPanelDrawText) {
  const ColorImage plain = Plain();
  window_->SetOverlay({.panel = true, .timing = true});
  const ColorImage img = DrawAndRead(Scene(), 2);
  const int w = img.width_px;
  auto text_in = [&](int x0, int x1, int y0, int y1) {
    int n = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) n += Differs(img, plain, x, y) && Grey(img, x, y) > 170;
    return n;
  };
  const int timing = text_in(w - 260, w - 10, 10, 110), panel = text_in(10, 260, 10, 160);
  std::printf("text pixels: timing window %d, panel %d\n", timing, panel);
  EXPECT_GT(timing, 150);
  EXPECT_GT(panel, 150);
}

// NaN poses, corners, keyframe points and times, a lost camera: skipped, nothing crashes, and
// nothing is drawn from a NaN.
TEST_F(OverlayTest, NonFiniteDataIsSkipped) {
  auto character = LoadCharacterDef(DefaultDataDir() / "kobito.toml");
  ASSERT_TRUE(character) << character.error().message();
  window_->SetCollisionShapes(*character);
  window_->SetOverlay(kAllOn);
  kobitos_.draws[0].T_table_body.q.x = kNaN;
  tags_[0].corners_px[2].y = kNaN;
  tags_[1].corners_px[0].x = 1e300;
  const std::array<double, 4> nan_k{kNaN, kNaN, 0, 1};
  labels_[1].k = nan_k;
  labels_[2] = {};
  timing_[0].ms = kNaN;
  SceneView view = Scene();
  view.T_table_can.p.y = kNaN;
  EXPECT_EQ(window_->Draw(view).kobitos_skipped, 1);
  view.T_camera_table.p.x = kNaN;
  EXPECT_EQ(window_->Draw(view).kobitos_drawn, 3);
  SceneView nothing;  // a frame and no data at all
  nothing.frame = View(shot_.image);
  EXPECT_EQ(window_->Draw(nothing).kobitos_drawn, 0);
}

// With every layer on, once each has been shown, a frame makes no heap allocation, neither the
// window's code nor Dear ImGui's.
TEST_F(OverlayTest, SteadyStateFramesAllocateNothing) {
  auto character = LoadCharacterDef(DefaultDataDir() / "kobito.toml");
  ASSERT_TRUE(character) << character.error().message();
  window_->SetCollisionShapes(*character);
  window_->SetOverlay(kAllOn);
  const SceneView view = Scene();
  for (int i = 0; i < 3; ++i) window_->Draw(view);
  const std::size_t before = g_allocations;
  for (int i = 0; i < 5; ++i) window_->Draw(view);
  const std::size_t made = g_allocations - before;
  std::printf("5 overlay frames: %zu allocations\n", made);
  EXPECT_EQ(made, 0u);
}

// What the overlay adds to a frame: Draw + ReadBack with every layer on against all off,
// alternating in the same run (reported, not asserted: shared machine, software GL).
TEST_F(OverlayTest, DrawTime) {
  auto character = LoadCharacterDef(DefaultDataDir() / "kobito.toml");
  ASSERT_TRUE(character) << character.error().message();
  window_->SetCollisionShapes(*character);
  const SceneView view = Scene();
  ColorImage img;
  std::array<std::vector<double>, 2> total_ms, cpu_ms;  // [0] off, [1] on
  for (int i = 0; i < 22; ++i) {
    const int on = i % 2;
    window_->SetOverlay(on ? kAllOn : OverlayToggles{});
    const auto start = std::chrono::steady_clock::now();
    const double cpu = window_->Draw(view).cpu_ms;
    window_->ReadBack(img);
    if (i < 2) continue;
    total_ms[on].push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    cpu_ms[on].push_back(cpu);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double off = median(total_ms[0]), on = median(total_ms[1]);
  std::printf(
      "Draw+ReadBack median: overlay off %.1f ms, every layer on %.1f ms (x%.2f); Draw's own CPU "
      "time %.1f vs %.1f ms\n",
      off, on, on / off, median(cpu_ms[0]), median(cpu_ms[1]));
  RecordProperty("overlay_on_over_off", std::to_string(on / off));
}

// Puts the cursor on window position (x, y) and lets the window see it. GLFW moves the cursor
// only for a focused window, and a test running in parallel that opens a window takes the focus
// (there is no window manager): so focus first, and retry.
bool MoveCursor(KobitoWindow& window, GLFWwindow* glfw, double x, double y) {
  for (int attempt = 0; attempt < 20; ++attempt) {
    glfwFocusWindow(glfw);
    glfwSetCursorPos(glfw, x, y);
    window.PollEvents();
    double cx = 0, cy = 0;
    glfwGetCursorPos(glfw, &cx, &cy);
    if (std::abs(cx - x) <= 1 && std::abs(cy - y) <= 1) return true;
  }
  return false;
}

// A visible 640x480 window shows the 1280x720 image at half size between 60 px bars. The cursor
// put where the table's origin is shown gives a pointer at the origin; in a bar, none.
TEST(RenderPointer, CursorOverTheImageFindsTheTablePoint) {
  WindowSettings settings = D().settings;
  settings.size_px = {640, 480};
  auto window = KobitoWindow::Create(settings, D().tracking.camera, D().model, D().table_m,
                                     Presentation::kVisible);
  ASSERT_TRUE(window) << window.error().message();
  PinGlDriver();
  const Shot shot = FirstShot();
  EXPECT_FALSE(window->PointerOnTable()) << "nothing drawn yet";
  window->Draw(SceneOf(shot, {}));
  GLFWwindow* glfw = glfwGetCurrentContext();  // the window's context is current after Draw
  ASSERT_NE(glfw, nullptr);
  // Away from the top-left corner, where other tests' windows (ctest runs them in parallel on one
  // display) open and could cover this one; scripts/test's virtual screen is 1280x1024.
  glfwSetWindowPos(glfw, 640, 520);
  window->PollEvents();
  int w = 0, h = 0;
  glfwGetWindowSize(glfw, &w, &h);
  ASSERT_EQ(w, 640);
  ASSERT_EQ(h, 480);
  for (const glm::dvec3& p :
       {glm::dvec3(0.0), glm::dvec3(0.2, 0.0, 0.25), glm::dvec3(-0.3, 0, 0)}) {
    const cv::Point2d px = ProjectCv(shot.truth, {p})[0];
    ASSERT_TRUE(MoveCursor(*window, glfw, (px.x + 0.5) * 0.5, 60 + (px.y + 0.5) * 0.5));
    const auto on_table = window->PointerOnTable();
    ASSERT_TRUE(on_table) << "cursor at " << px << " (image px)";
    // The X server puts the cursor on a whole window pixel (two image pixels): the table point
    // expected is OpenCV's under the cursor where it really is.
    double cx = 0, cy = 0;
    glfwGetCursorPos(glfw, &cx, &cy);
    const glm::dvec3 expected = TableUnderPixel(shot.truth, {cx * 2 - 0.5, (cy - 60) * 2 - 0.5});
    std::printf(
        "pointer aimed at (%.3f, %.3f, %.3f), cursor on a whole pixel: at (%.4f, %.4f, %.4f), "
        "%.2f mm from OpenCV's point under the cursor\n",
        p.x, p.y, p.z, on_table->x, on_table->y, on_table->z,
        1e3 * glm::distance(*on_table, expected));
    EXPECT_LT(glm::distance(*on_table, expected), 0.5e-3);
    EXPECT_LT(glm::distance(*on_table, p), 0.005);
    EXPECT_FALSE(window->PointerHeld());
  }
  ASSERT_TRUE(MoveCursor(*window, glfw, 320, 30));  // the top bar
  EXPECT_FALSE(window->PointerOnTable());
}

}  // namespace
}  // namespace kobito::window
