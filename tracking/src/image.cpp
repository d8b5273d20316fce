#include "kobito/tracking/image.hpp"

#include <cassert>
#include <opencv2/imgcodecs.hpp>
#include <system_error>

namespace kobito::tracking {

Result<void> SavePng(const std::filesystem::path& png_file, int width_px, int height_px,
                     int channels, std::span<const std::uint8_t> bytes) {
  assert(bytes.size() == size_t(width_px) * height_px * channels);
  const cv::Mat mat(height_px, width_px, CV_8UC(channels), const_cast<std::uint8_t*>(bytes.data()));
  std::filesystem::path partial = png_file;
  partial += ".partial.png";
  bool written = false;
  try {
    written = cv::imwrite(partial.string(), mat);
  } catch (const cv::Exception& e) {
    return Fail(png_file.string(), std::string("cannot write the PNG: ") + e.what());
  }
  if (!written)
    return Fail(png_file.string(), "cannot write the PNG (folder missing or not writable?)");
  std::error_code ec;
  std::filesystem::rename(partial, png_file, ec);
  if (ec) return Fail(png_file.string(), "cannot write the PNG: " + ec.message());
  return {};
}

}  // namespace kobito::tracking
