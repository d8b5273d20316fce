#include "kobito/calibration/image_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "kobito/tracking/cv_util.hpp"

namespace kobito::calibration {
namespace {

std::uint32_t Crc32(const std::uint8_t* data, size_t n, std::uint32_t crc = 0) {
  crc = ~crc;
  for (size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

void PutBigEndian(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(std::uint8_t(v >> shift));
}

}  // namespace

Result<tracking::GrayImage> ReadGrayImage(const std::filesystem::path& file) {
  cv::Mat decoded;
  try {
    decoded = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    return Fail(file.string(), fmt::format("cannot read the image: {}", e.err));
  }
  if (decoded.empty()) return Fail(file.string(), "cannot read the image");
  tracking::GrayImage image;
  image.width = decoded.cols;
  image.height = decoded.rows;
  image.pixels.resize(decoded.total());
  decoded.copyTo(tracking::View(image));
  return image;
}

Result<std::vector<std::uint8_t>> EncodePng(const tracking::GrayImage& image, double dpi) {
  std::vector<std::uint8_t> png;
  try {
    if (!cv::imencode(".png", tracking::View(image), png)) return Fail("png", "cannot encode");
  } catch (const cv::Exception& e) {
    return Fail("png", fmt::format("cannot encode: {}", e.err));
  }
  if (dpi <= 0) return png;
  // pHYs right after IHDR (8-byte signature, then IHDR: 4 length + 4 type + 13 data + 4 CRC).
  constexpr size_t kAfterIhdr = 8 + 4 + 4 + 13 + 4;
  if (png.size() < kAfterIhdr) return Fail("png", "encoder returned no image");
  std::vector<std::uint8_t> chunk;
  PutBigEndian(chunk, 9);
  const size_t type_at = chunk.size();
  for (char c : std::string_view("pHYs")) chunk.push_back(std::uint8_t(c));
  const auto px_per_m = std::uint32_t(std::lround(dpi / 0.0254));
  PutBigEndian(chunk, px_per_m);
  PutBigEndian(chunk, px_per_m);
  chunk.push_back(1);  // unit: metre
  PutBigEndian(chunk, Crc32(chunk.data() + type_at, chunk.size() - type_at));
  png.insert(png.begin() + kAfterIhdr, chunk.begin(), chunk.end());
  return png;
}

}  // namespace kobito::calibration
