// Image files for calibration: reading captured views and encoding PNGs (sheets, saved views),
// which are written with WriteFileAtomically (kobito/config/durable_file.hpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/tracking/image.hpp"

namespace kobito::calibration {

// Any image OpenCV decodes (png, jpg, pgm, bmp, tif), converted to grey.
Result<tracking::GrayImage> ReadGrayImage(const std::filesystem::path& file);

// PNG bytes of `image`; with dpi > 0 the PNG says its resolution (a pHYs chunk), so viewers and
// printers give it its physical size.
Result<std::vector<std::uint8_t>> EncodePng(const tracking::GrayImage& image, double dpi = 0);

}  // namespace kobito::calibration
