// The lens warp: the CG is rendered through the camera's ideal pinhole into a buffer that covers
// the whole undistorted field of the image, then drawn into the (distorted) output image through
// a grid mesh whose vertices sit on output pixels and whose texture coordinates are those pixels
// undistorted. Between vertices the map is linear; docs/kobito-window.md gives the error.
#pragma once

#include <glm/vec2.hpp>
#include <vector>

#include "kobito/config/tracking_def.hpp"

namespace kobito::window {

struct LensWarp {
  // The CG buffer: pixels of the ideal pinhole (same fx, fy, cx, cy) from `origin_px` on.
  glm::ivec2 origin_px{0};
  glm::ivec2 size_px{0};
  // Grid vertices row by row, (columns x rows): output pixel (OpenCV convention: (0, 0) is the
  // centre of the top-left pixel) and the same ray's position in the CG buffer's pixels.
  int columns = 0, rows = 0;
  std::vector<glm::vec2> output_px;
  std::vector<glm::vec2> buffer_px;
};

// Grid cells of about `cell_px` pixels over the image, borders included.
LensWarp MakeLensWarp(const CameraModel& camera, int cell_px);

}  // namespace kobito::window
