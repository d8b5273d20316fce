// Camera frames as the tracking module passes them around: 8-bit grey, row-major, no padding.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "kobito/config/error.hpp"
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

// Writes 8-bit pixels (`channels` 1: grey, 3: BGR; rows of width_px * channels bytes) as a PNG.
// Encoded in memory and written through WriteFileAtomically (kobito/config/durable_file.hpp), so a
// failed write leaves an existing file alone; the error names the file.
Result<void> SavePng(const std::filesystem::path& png_file, int width_px, int height_px,
                     int channels, std::span<const std::uint8_t> bytes);

}  // namespace kobito::tracking
