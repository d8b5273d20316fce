// From a window position to the table: the display mapping that Present draws the image through,
// and the undistorted ray through an image pixel met with the table plane. Internal to
// window/src; pure math, so unit tests need no window.
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <optional>

#include "kobito/config/tracking_def.hpp"
#include "kobito/config/types.hpp"
#include "kobito/window/settings.hpp"

namespace kobito::window {

// The image scaled to fit a framebuffer, keeping its aspect ratio, centred between black bars.
// Framebuffer pixels from the top-left corner, y down.
struct Letterbox {
  glm::ivec2 origin_px{0};  // the image's top-left corner
  glm::ivec2 size_px{0};    // the image's drawn size
};
Letterbox FitImage(glm::ivec2 image_px, glm::ivec2 framebuffer_px);

// The display mapping as one projective map from image positions to framebuffer positions, both
// continuous from the top-left corner, y down ((0, 0) is the image's top-left pixel's corner).
// kFit with no rotation is FitImage's letterbox. A framebuffer of no size gives the zero matrix.
glm::dmat3 ScreenFromImage(const DisplayMapping& display, glm::ivec2 image_px,
                           glm::ivec2 framebuffer_px);

// Where the centre of image pixel `px` (OpenCV: (0, 0) is the top-left pixel's centre) is shown.
glm::dvec2 ScreenPosOf(const glm::dmat3& screen_from_image, glm::dvec2 px);

// The image pixel (OpenCV) shown at a framebuffer position; none outside the image.
std::optional<glm::dvec2> ImagePixelAt(const glm::dmat3& screen_from_image, glm::ivec2 image_px,
                                       glm::dvec2 framebuffer_pos);

// The ideal pinhole point (x/z, y/z) of the ray the camera images at `px`: the inverse of
// tracking::Project. None if the iteration does not converge to 1e-6 px (far outside the image,
// where the distortion polynomial folds).
std::optional<glm::dvec2> UndistortPixel(const CameraModel& camera, glm::dvec2 px);

// Where the ray through image pixel `px` meets the table plane y = 0, table frame; none when it
// does not (parallel, or behind the camera) or `px` cannot be undistorted.
std::optional<glm::dvec3> TableUnderPixel(const CameraModel& camera, const Pose& T_camera_table,
                                          glm::dvec2 px);

}  // namespace kobito::window
