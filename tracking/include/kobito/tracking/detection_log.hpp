// The detection log (`kobito track --detections`), JSON Lines: per camera frame its stamp, the
// kind of detection pass (the full frame, or regions and which) and every accepted detection with
// its id, hamming, decision margin and corners, through the JSON writer. Numbers are printed in
// their shortest exact form, so the corners and margins are the tag track's to the bit
// (docs/tracking.md, "Detection log").
#pragma once

#include <optional>
#include <span>
#include <string>

#include "kobito/config/error.hpp"
#include "kobito/tracking/detector.hpp"
#include "kobito/tracking/tag_track.hpp"

namespace kobito::tracking {

// One line, without the newline; `t_s` is the time since the first frame. `regions` are the
// regions of a region pass (std::nullopt: not known, e.g. a replay planned a full-frame pass where
// the track recorded a region pass); they are not printed for a full-frame pass.
Result<std::string> DetectionLogLine(const TagTrackFrame& frame, double t_s,
                                     std::optional<std::span<const PixelRect>> regions);

}  // namespace kobito::tracking
