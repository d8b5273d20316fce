// What the Kobito Window draws in one frame (docs/kobito-window.md): the camera frame, the table,
// the can and the Kobitos posed on it, and the debug overlay's and the calibration guide's data.
// Plain views into the caller's data, valid during KobitoWindow::Draw.
#pragma once

#include <array>
#include <cstdint>
#include <glm/vec2.hpp>
#include <span>
#include <string>
#include <string_view>

#include "kobito/animation/skeleton.hpp"
#include "kobito/config/types.hpp"
#include "kobito/tracking/image.hpp"

namespace kobito::window {

// An 8-bit camera frame: row-major without padding, 1 channel (grey) or 3 (B, G, R as OpenCV).
struct FrameView {
  int width_px = 0;
  int height_px = 0;
  int channels = 1;
  std::span<const std::uint8_t> pixels;  // width_px * height_px * channels bytes
};
inline FrameView View(const tracking::GrayImage& image) {
  return {image.width, image.height, 1, image.pixels};
}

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
  std::string_view action;    // e.g. ActionName(Action), kobito/config/action.hpp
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
  double can_size_m = 0.0;  // the cube's edge, WorldDef::can_size_m
  bool can_present = true;  // false: no can proxy (can not tracked)
  std::span<const KobitoDraw> kobitos;
  OverlayView overlay{};
};

}  // namespace kobito::window
