// The Kobito Window (shared/DESIGN.md, issue 5): the camera frame as background with the Kobitos
// drawn into it from their poses, hidden behind the can, casting soft shadows on the table.
// docs/kobito-window.md describes the passes and the lens-distortion scheme.
//
// Registration: the CG is rendered through the ideal pinhole of the camera model and then warped
// by the model's plumb-bob distortion, so it lands on the raw (distorted) camera frame, which is
// copied pixel for pixel. The drawn image has the camera's size; the window shows it through the
// display mapping (WindowSettings::display: letterboxed by default, or cropped, rotated, mirrored,
// or through a homography), and --screenshot saves it at the camera's size.
//
// The debug overlay (Dear ImGui, off by default) draws into the same image, so a screenshot
// shows it only while it is on; docs/kobito-window.md "Debug overlay" lists its keys and layers.
//
// Threading: a KobitoWindow owns a GL context; create it, draw and destroy it on one thread.
// GLFW is started by the first Create and ended at process exit; destroy windows before that.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kobito/animation/model.hpp"
#include "kobito/animation/skeleton.hpp"
#include "kobito/config/character_def.hpp"
#include "kobito/config/error.hpp"
#include "kobito/config/types.hpp"
#include "kobito/tracking/image.hpp"
#include "kobito/tracking/tracking_def.hpp"

namespace kobito::runtime {

// How the drawn image is shown on the window's framebuffer: the display calibration
// (docs/kobito-window.md "Display mapping"; ApplyDisplay in display_calibration.hpp fills it from
// the site file). The default is the letterbox.
struct DisplayMapping {
  enum class Fill {
    kFit,         // the whole image, scaled to fit, between black bars
    kCrop,        // the framebuffer filled, the image's overflow cut off
    kHomography,  // through screen_from_image
  };
  Fill fill = Fill::kFit;
  int rotation_deg = 0;  // kFit, kCrop: 0, 90, 180 or 270, the image turned clockwise
  bool mirror_x = false, mirror_y = false;  // kFit, kCrop: flipped left-right, upside down
  // kHomography: image pixels to framebuffer pixels (both OpenCV: (0, 0) is the top-left pixel's
  // centre); holds any rotation or mirroring itself.
  glm::dmat3 screen_from_image{1.0};
};

// config/default/window.toml.
struct WindowSettings {
  // [window]
  std::string title = "Kobito Window";
  bool fullscreen = false;
  int monitor = 0;                // fullscreen: index into the connected monitors (0: primary)
  glm::ivec2 size_px{1280, 720};  // windowed: the window's initial size; resizable
  bool vsync = true;
  // [look]
  std::vector<glm::dvec3> kobito_colours{{0.15, 0.75, 0.20}};  // sRGB 0..1, by KobitoDraw::colour
  double ambient = 0.45;                                       // unlit share of a colour
  glm::dvec3 light_dir{0.28, 0.94, 0.19};  // unit, towards the light, table frame
  // [shadow]
  int map_px = 2048;          // shadow map edge, texels
  double softness_m = 0.004;  // penumbra radius on the table
  double darkness = 0.5;      // share of the light a full shadow takes from the table
  bool can_casts = true;      // the can proxy casts a shadow too
  // [clip]
  double near_m = 0.02, far_m = 10.0;  // camera clip planes
  // [overlay] (the debug overlay; colours sRGB 0..1)
  double line_px = 2.0;                           // outline, axis and wireframe thickness
  double table_axis_m = 0.10, can_axis_m = 0.06;  // length of the drawn frame axes
  glm::dvec3 tag_colour{1.0, 0.85, 0.0};
  glm::dvec3 floor_shape_colour{0.0, 0.9, 0.9};  // CharacterDef::floor_contact
  glm::dvec3 can_shape_colour{1.0, 0.3, 0.9};    // CharacterDef::can_contact
  // The calibration guide's regions: shaded from missing (nothing captured) to covered.
  glm::dvec3 guide_missing_colour{0.9, 0.1, 0.1};
  glm::dvec3 guide_covered_colour{0.1, 0.85, 0.2};
  double guide_shade = 0.35;  // the shading's opacity over the camera image
  // Not in window.toml: the site calibration's [display] (ApplyDisplay).
  DisplayMapping display;
};

// Reads window.toml; errors name file:line and field (unknown fields are errors).
Result<WindowSettings> LoadWindowSettings(const std::filesystem::path& file);

// A connected monitor, as GLFW reports it; `index` is WindowSettings::monitor.
struct MonitorInfo {
  int index = 0;
  std::string name;
  glm::ivec2 mode_px{0};  // the current video mode
  int refresh_hz = 0;
  bool primary = false;
};
// Fails with GLFW's message when there is no display.
Result<std::vector<MonitorInfo>> ListMonitors();

// An 8-bit camera frame: row-major without padding, 1 channel (grey) or 3 (B, G, R as OpenCV).
struct FrameView {
  int width_px = 0;
  int height_px = 0;
  int channels = 1;
  std::span<const std::uint8_t> pixels;  // width_px * height_px * channels bytes
};
FrameView View(const tracking::GrayImage& image);

// One Kobito to draw. `pose` (owned by the caller, valid during Draw) holds the model's joints.
struct KobitoDraw {
  Pose T_table_body;
  const animation::Pose* pose = nullptr;
  int colour = 0;  // index into WindowSettings::kobito_colours, taken modulo their count
};

// A detected tag's outline, as tracking::TagDetection gives it.
struct TagOutline {
  int id = 0;
  std::array<glm::dvec2, 4> corners_px;  // OpenCV pixels of the frame ((0, 0): top-left centre)
};

// What a Kobito is doing, written next to it. Views into the caller's data, valid during Draw.
struct KobitoLabel {
  std::string_view posture;   // e.g. sim::Name(Posture)
  std::string_view action;    // e.g. sim::Name(Action)
  std::string_view set;       // keyframe set, animation::Animator::set_name()
  std::span<const double> k;  // the keyframe-space point, animation::Animator::k()
};

// One measured time, e.g. {"detect", 2.1} or {"latency", 14.0}; `name` valid during Draw.
struct StageTime {
  std::string_view name;
  double ms = 0;
};

// An image region of the calibration guide, OpenCV pixels: x from lo.x to hi.x, y likewise.
struct GuideRegion {
  glm::dvec2 lo_px{0.0}, hi_px{0.0};
  double covered = 0;  // 0 (nothing captured there) .. 1 (covered): shaded missing .. covered
};

// Live camera calibration's guidance (`kobito calibrate camera`, docs/calibration.md): drawn
// whenever given, whatever the debug overlay's toggles. Views into the caller's data.
struct GuideView {
  std::span<const GuideRegion> regions;
  std::span<const glm::dvec2> points_px;  // this frame's detected board points
  std::span<const std::string> lines;     // the text panel, top first
  bool flash = false;                     // a view was just captured: a border round the image
};

// The debug overlay's per-frame data; empty spans leave those layers without data. Drawn only
// for the layers switched on (KobitoWindow::SetOverlay, keys, panel); non-finite values skipped.
struct OverlayView {
  std::span<const TagOutline> tags;     // this frame's detections
  std::span<const KobitoLabel> labels;  // by index of SceneView::kobitos; may be shorter
  std::span<const StageTime> timing;    // in the order shown
  const GuideView* guide = nullptr;     // none: no calibration guide
};

// Everything one frame shows, all derived from the frame drawn as background.
struct SceneView {
  FrameView frame;  // the camera model's size
  Pose T_camera_table;
  Pose T_table_can;
  double can_edge_m = 0.08;
  bool can_present = true;  // false: no can proxy (can not tracked)
  std::span<const KobitoDraw> kobitos;
  OverlayView overlay{};
};

// The debug overlay's layers (docs/kobito-window.md "Debug overlay"), all off by default. Keys:
// F1 the panel, 1-5 the layers in this order, 0 everything off.
struct OverlayToggles {
  bool panel = false;   // the ImGui panel with these switches
  bool tags = false;    // detected tag outlines and ids
  bool axes = false;    // the table's and the can's frames (x red, y green, z blue)
  bool shapes = false;  // each Kobito's collision hulls, wireframe (SetCollisionShapes)
  bool labels = false;  // each Kobito's posture, action, keyframe set and point
  bool timing = false;  // OverlayView::timing
  bool operator==(const OverlayToggles&) const = default;
};

struct DrawStats {
  int kobitos_drawn = 0;
  int kobitos_skipped = 0;  // non-finite body pose or joint rotation: not drawn
  double cpu_ms = 0;        // time spent in Draw (GL commands issued; the GPU may still run)
};

// A drawn image: camera size, rows top first, B, G, R bytes.
struct ColorImage {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> bgr;
};

enum class Presentation { kVisible, kHidden };  // kHidden: no window shown (headless, tests)

class KobitoWindow {
 public:
  // Opens the window (fullscreen or windowed per `settings`; hidden for kHidden) with an OpenGL
  // 3.3 core context and builds the GPU resources. `table_size_m`: the table top's width (x) and
  // depth (z), where shadows fall. Fails with GLFW's or GL's message (no display, no GL 3.3,
  // monitor index out of range).
  static Result<KobitoWindow> Create(const WindowSettings& settings,
                                     const tracking::CameraModel& camera,
                                     const animation::Model& model, glm::dvec2 table_size_m,
                                     Presentation presentation);
  ~KobitoWindow();
  KobitoWindow(KobitoWindow&&) noexcept;
  KobitoWindow& operator=(KobitoWindow&&) noexcept;

  // Draws one frame and, when visible, shows it. Asserts that the frame has the camera's size and
  // 1 or 3 channels and that each pose has the model's joints. Does not allocate.
  DrawStats Draw(const SceneView& scene);
  // The last drawn image (blocks until the GPU is done). `out` is resized on first use only.
  void ReadBack(ColorImage& out) const;
  // What the window's framebuffer shows of the last drawn image, through settings.display: the
  // framebuffer's size, black outside the image. Also for hidden windows (drawn off screen).
  void ReadBackScreen(ColorImage& out);
  // Writes the last drawn image as PNG (beside the target, then renamed over it).
  Result<void> SaveScreenshot(const std::filesystem::path& png_file) const;
  // Processes window events (the overlay's keys among them) and updates the pointer; true once
  // the user closed the window or pressed Escape.
  bool PollEvents();

  // The overlay's layers; the keys and the panel change them too.
  void SetOverlay(const OverlayToggles& toggles);
  OverlayToggles Overlay() const;
  // The hulls the `shapes` layer draws in each Kobito's body frame: `character`'s floor_contact
  // and can_contact. Until called, that layer draws nothing.
  void SetCollisionShapes(const CharacterDef& character);

  // As of the last PollEvents, with the T_camera_table of the last Draw: where the ray through
  // the cursor (window pixels -> image pixels through the display mapping -> undistorted ray) meets
  // the table plane y = 0, in the table frame (metres; not limited to the table top). None when the
  // cursor is outside the image or the window (unless held), the ray misses the plane, or nothing
  // was drawn yet.
  std::optional<glm::dvec3> PointerOnTable() const;
  // The left button is down and was pressed over the image, not over the overlay's panel.
  bool PointerHeld() const;

 private:
  struct Impl;
  explicit KobitoWindow(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace kobito::runtime
