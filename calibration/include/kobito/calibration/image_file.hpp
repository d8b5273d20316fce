// Image files for calibration: reading captured views and writing PNGs (sheets, saved views).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/tracking/image.hpp"

namespace kobito::calibration {

// Any image OpenCV decodes (png, jpg, pgm, bmp, tif), converted to grey.
Result<tracking::GrayImage> ReadGrayImage(const std::filesystem::path& file);

// PNG bytes of `image`; with dpi > 0 the PNG says its resolution (a pHYs chunk), so viewers and
// printers give it its physical size.
Result<std::vector<std::uint8_t>> EncodePng(const tracking::GrayImage& image, double dpi = 0);

// Writes `bytes` to `file` through `file`.partial and a durable rename (durable_file.hpp), so that
// an interrupted write or a power cut never leaves a half file under the real name.
Result<void> WriteFileAtomically(const std::filesystem::path& file, std::string_view bytes);

}  // namespace kobito::calibration
