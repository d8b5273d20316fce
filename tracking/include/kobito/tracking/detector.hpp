// AprilTag detection (the apriltag library) over a whole frame or over regions of it.
#pragma once

#include <array>
#include <glm/vec2.hpp>
#include <memory>
#include <span>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/tracking/image.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::tracking {

// The families TagDetector::Create takes, by name, with their number of codes (the files' tag
// families are checked against these: kobito/config/tracking_def.hpp).
const TagFamilies& KnownTagFamilies();

struct TagDetection {
  int id = 0;
  int hamming = 0;   // bits corrected
  float margin = 0;  // decision margin: higher is more reliable
  // Corners in OpenCV pixel coordinates (pixel (0, 0) is the centre of the top-left pixel), in the
  // order of TagCornersInTag: bottom-left, bottom-right, top-right, top-left of the printed tag.
  std::array<glm::dvec2, 4> corners_px;
};

struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
};

class TagDetector {
 public:
  static Result<TagDetector> Create(const DetectorSettings& settings);
  ~TagDetector();
  TagDetector(TagDetector&&) noexcept;
  TagDetector& operator=(TagDetector&&) noexcept;

  // Tags in the whole image, decimated by settings.quad_decimate; rejected by hamming distance and
  // decision margin. Sorted by id.
  std::vector<TagDetection> Detect(const GrayImage& image);
  // Tags inside the regions (clipped to the image), at settings.roi_decimate. A tag found in two
  // overlapping regions is reported once. Sorted by id.
  std::vector<TagDetection> DetectInRegions(const GrayImage& image,
                                            std::span<const PixelRect> regions);

  const DetectorSettings& settings() const;

 private:
  struct Impl;
  explicit TagDetector(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace kobito::tracking
