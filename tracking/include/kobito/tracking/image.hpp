// Camera frames as the tracking module passes them around: 8-bit grey, row-major, no padding.
#pragma once

#include <cstdint>
#include <vector>

#include "kobito/config/types.hpp"

namespace kobito::tracking {

struct GrayImage {
  int width = 0;                     // px
  int height = 0;                    // px
  std::vector<std::uint8_t> pixels;  // width * height bytes, row after row

  std::uint8_t at(int x, int y) const { return pixels[static_cast<size_t>(y) * width + x]; }
};

// One camera frame and the steady_clock time of its exposure (mid-exposure where known).
struct Frame {
  GrayImage image;
  StampNs stamp_ns = 0;
  std::int64_t index = 0;  // 0, 1, 2, ... in the order the source delivered them
};

}  // namespace kobito::tracking
