// How the Kobito Window shows the drawn camera image on its framebuffer: the site calibration's
// [display] mapping (docs/calibration.md, "Display"; site_calibration_def.hpp reads it,
// `kobito calibrate display` writes it) and what the window draws through (docs/kobito-window.md,
// "Display mapping"). The default is the letterbox.
#pragma once

#include <array>
#include <glm/mat3x3.hpp>
#include <string_view>

namespace kobito {

struct DisplayMapping {
  enum class Fill {
    kFit,         // the whole image, scaled to fit, between black bars
    kCrop,        // the framebuffer filled, the image's overflow cut off
    kHomography,  // through screen_from_image
  };
  enum class Mirror { kNone, kHorizontal, kVertical };  // left-right, upside down
  // As the site file and `kobito calibrate display` name them ([display] mapping, mirror).
  static constexpr std::array<std::string_view, 3> kFillNames = {"fit", "crop", "homography"};
  static constexpr std::array<std::string_view, 3> kMirrorNames = {"none", "horizontal",
                                                                   "vertical"};

  Fill fill = Fill::kFit;
  int rotation_deg = 0;           // kFit, kCrop: 0, 90, 180 or 270, the image turned clockwise
  Mirror mirror = Mirror::kNone;  // kFit, kCrop: after the turn
  // kHomography: image pixels to framebuffer pixels (both OpenCV: (0, 0) is the top-left pixel's
  // centre); holds any rotation or mirroring itself.
  glm::dmat3 screen_from_image{1.0};
};

}  // namespace kobito
