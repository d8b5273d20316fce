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

#include <cstdint>
#include <filesystem>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kobito/animation/model.hpp"
#include "kobito/config/error.hpp"
#include "kobito/config/kobito_def.hpp"
#include "kobito/config/tracking_def.hpp"
#include "kobito/window/scene.hpp"
#include "kobito/window/settings.hpp"

namespace kobito::window {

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
  static Result<KobitoWindow> Create(const WindowSettings& settings, const CameraModel& camera,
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
  // Writes the last drawn image as PNG (tracking::SavePng: durably, through a PartialFile).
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

}  // namespace kobito::window
