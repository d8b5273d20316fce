// The Kobito Window's settings (docs/kobito-window.md): config/default/window.toml's WindowDef, and
// the display mapping through which the window shows the drawn image (the site calibration's
// [display], docs/calibration.md).
#pragma once

#include <filesystem>
#include <glm/vec2.hpp>

#include "kobito/config/display_mapping.hpp"
#include "kobito/config/error.hpp"
#include "kobito/config/window_def.hpp"

namespace kobito::window {

// What the window is opened with: window.toml (kobito/config/window_def.hpp) and, not in it, the
// site calibration's [display] (ApplyDisplay).
struct WindowSettings : WindowDef {
  DisplayMapping display;
};

// Reads window.toml (LoadWindowDef); the display is the letterbox until ApplyDisplay.
Result<WindowSettings> LoadWindowSettings(const std::filesystem::path& file);

}  // namespace kobito::window
