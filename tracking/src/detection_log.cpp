#include "kobito/tracking/detection_log.hpp"

#include <fmt/format.h>

#include "kobito/config/json_writer.hpp"

namespace kobito::tracking {

Result<std::string> DetectionLogLine(const TagTrackFrame& frame, double t_s,
                                     std::optional<std::span<const PixelRect>> regions) {
  json::Json line = {{"t", t_s},
                     {"frame", frame.frame},
                     {"stamp_ns", frame.stamp_ns},
                     {"pass", frame.full_frame ? "full" : "roi"}};
  if (!frame.full_frame) {
    json::Json& list = line["regions"];  // null when not known
    if (regions)
      for (const PixelRect& r : *regions) list.push_back({r.x, r.y, r.width, r.height});
  }
  json::Json& detections = line["detections"] = json::Json::array();
  for (const TagDetection& d : frame.detections) {
    json::Json corners = json::Json::array();
    for (const auto& c : d.corners_px) corners.push_back({c.x, c.y});
    detections.push_back(
        {{"id", d.id}, {"hamming", d.hamming}, {"margin", d.margin}, {"corners", corners}});
  }
  return json::Write(line, {.layout = json::Layout::kSpaced},
                     fmt::format("the detection log: frame {}", frame.frame));
}

}  // namespace kobito::tracking
