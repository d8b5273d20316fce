#include "kobito/tracking/image.hpp"

#include <cassert>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "kobito/config/durable_file.hpp"

namespace kobito::tracking {

Result<void> SavePng(const std::filesystem::path& png_file, int width_px, int height_px,
                     int channels, std::span<const std::uint8_t> bytes) {
  assert(bytes.size() == size_t(width_px) * height_px * channels);
  const cv::Mat mat(height_px, width_px, CV_8UC(channels), const_cast<std::uint8_t*>(bytes.data()));
  std::vector<std::uint8_t> png;
  try {
    if (!cv::imencode(".png", mat, png)) return Fail(png_file.string(), "cannot encode the PNG");
  } catch (const cv::Exception& e) {
    return Fail(png_file.string(), std::string("cannot encode the PNG: ") + e.what());
  }
  return WriteFileAtomically(png_file, png, "the PNG");
}

}  // namespace kobito::tracking
