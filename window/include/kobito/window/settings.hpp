// The Kobito Window's settings (docs/kobito-window.md): config/default/window.toml's WindowDef, and
// the display mapping through which the window shows the drawn image (the site calibration's
// [display], docs/calibration.md).
#pragma once

#include <filesystem>
#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>

#include "kobito/config/error.hpp"
#include "kobito/config/window_def.hpp"

namespace kobito::runtime {

// How the drawn image is shown on the window's framebuffer: the display calibration
// (docs/kobito-window.md "Display mapping"; ApplyDisplay in kobito/runtime/installation.hpp fills
// it from the site file). The default is the letterbox.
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

// What the window is opened with: window.toml (kobito/config/window_def.hpp) and, not in it, the
// site calibration's [display] (ApplyDisplay).
struct WindowSettings : WindowDef {
  DisplayMapping display;
};

// Reads window.toml (LoadWindowDef); the display is the letterbox until ApplyDisplay.
Result<WindowSettings> LoadWindowSettings(const std::filesystem::path& file);

}  // namespace kobito::runtime
