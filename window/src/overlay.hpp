// The Kobito Window's debug overlay (docs/kobito-window.md "Debug overlay"): Dear ImGui draws the
// layers and panels in the output image's pixels, straight over the output image. Internal to
// window/src.
#pragma once

#include <array>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "gl_objects.hpp"
#include "kobito/window/window.hpp"
#include "lens_warp.hpp"

struct ImGuiContext;
struct ImDrawList;

namespace kobito::window {

// The edges of the convex hull of `points`, as index pairs (i < j): the segments along which
// some plane touches the hull in exactly that segment, so face diagonals are not edges.
std::vector<std::array<int, 2>> HullEdges(std::span<const glm::dvec3> points);

// The window's input as the overlay's panel sees it.
struct OverlayInput {
  std::optional<glm::dvec2> cursor_px;  // image pixels (OpenCV), none outside the image
  std::array<bool, 3> buttons{};        // left, right, middle: down, or pressed since last frame
  double dt_s = 1.0 / 60.0;
};

class DebugOverlay {
 public:
  // With the window's GL context current. `head_m`: how far above a Kobito's feet its label sits.
  static Result<std::unique_ptr<DebugOverlay>> Create(const WindowSettings& settings,
                                                      const CameraModel& camera,
                                                      const LensWarp& warp, double head_m);
  ~DebugOverlay();  // with the GL context current
  DebugOverlay(const DebugOverlay&) = delete;
  DebugOverlay& operator=(const DebugOverlay&) = delete;

  void SetShapes(const CharacterDef& character);

  // Draws the calibration guide if the scene has one, the layers `toggles` switches on, and the
  // panel (whose checkboxes may switch them), over the output image of framebuffer `output_fbo`.
  // Allocates nothing of its own once every layer has been shown (ImGui keeps its buffers).
  void Draw(const SceneView& scene, const OverlayInput& input, OverlayToggles& toggles,
            GLuint output_fbo);
  // The cursor was over the panel at the last Draw: a press there is the panel's. Meaningless if
  // the last frame drew no overlay.
  bool WantsMouse() const;

 private:
  struct Shape {
    std::vector<glm::dvec3> points_m;  // body frame
    std::vector<std::array<int, 2>> edges;
    std::uint32_t colour = 0;
  };

  DebugOverlay() = default;
  // The overlay position (ImGui: (0, 0) is the top-left pixel's corner) of a point in the frame
  // T_camera_x maps to the camera; none behind the near plane or outside the lens model's field.
  bool ScreenOf(const Pose& T_camera_x, const glm::dvec3& p_x, float& x, float& y) const;
  // The segment a..b of frame x, in `pieces` straight pieces so the distortion bends it.
  void Segment(ImDrawList& list, const Pose& T_camera_x, const glm::dvec3& a, const glm::dvec3& b,
               std::uint32_t colour, int pieces) const;
  void DrawLayers(ImDrawList& list, const SceneView& scene, const OverlayToggles& toggles) const;
  void DrawPanels(const SceneView& scene, OverlayToggles& toggles) const;
  // The calibration guide: shaded regions and points into `list`, and its text panel.
  void DrawGuide(ImDrawList& list, const GuideView& guide) const;

  ImGuiContext* imgui_ = nullptr;
  bool backend_ = false;  // ImGui's OpenGL 3 backend is initialised
  WindowSettings settings_;
  CameraModel camera_;
  glm::dvec2 field_lo_px_{0.0}, field_hi_px_{0.0};  // ideal pinhole pixels the lens model covers
  double head_m_ = 0;
  std::vector<Shape> shapes_;
};

}  // namespace kobito::window
