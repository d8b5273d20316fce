#include "kobito/tracking/detection_log.hpp"

#include <fmt/format.h>

namespace kobito::tracking {

std::string DetectionLogLine(const TagTrackFrame& frame, double t_s,
                             std::optional<std::span<const PixelRect>> regions) {
  std::string line = fmt::format(R"({{"t": {}, "frame": {}, "stamp_ns": {}, "pass": "{}")", t_s,
                                 frame.frame, frame.stamp_ns, frame.full_frame ? "full" : "roi");
  if (!frame.full_frame) {
    if (!regions) {
      line += R"(, "regions": null)";
    } else {
      line += R"(, "regions": [)";
      for (size_t i = 0; i < regions->size(); ++i) {
        const PixelRect& r = (*regions)[i];
        line += fmt::format("{}[{}, {}, {}, {}]", i ? ", " : "", r.x, r.y, r.width, r.height);
      }
      line += "]";
    }
  }
  line += R"(, "detections": [)";
  for (size_t i = 0; i < frame.detections.size(); ++i) {
    const TagDetection& d = frame.detections[i];
    const auto& c = d.corners_px;
    line += fmt::format(
        R"({}{{"id": {}, "hamming": {}, "margin": {}, "corners": [[{}, {}], [{}, {}], [{}, {}], )"
        R"([{}, {}]]}})",
        i ? ", " : "", d.id, d.hamming, d.margin, c[0].x, c[0].y, c[1].x, c[1].y, c[2].x, c[2].y,
        c[3].x, c[3].y);
  }
  line += "]}";
  return line;
}

}  // namespace kobito::tracking
