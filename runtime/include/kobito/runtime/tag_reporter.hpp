// Warns when a tag of the table's or the can's layout is seen more than once in one frame: a tag
// printed twice, or another object with the same id in view. The tracker then uses only the most
// reliable of them (the highest decision margin), so a pose can be missing or wrong without any
// other sign. Logged once per tag id and run, with the count seen.
#pragma once

#include <cstdint>
#include <set>
#include <span>
#include <vector>

#include "kobito/runtime/logger.hpp"
#include "kobito/tracking/detector.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::runtime {

class RepeatedTagReporter {
 public:
  // Keeps a reference to `def`.
  explicit RepeatedTagReporter(const tracking::TrackingConfig& def) : def_(&def) {}
  // One frame's detections.
  void Observe(std::span<const tracking::TagDetection> detections, std::int64_t frame, Logger& log);

 private:
  const tracking::TrackingConfig* def_;
  std::vector<int> ids_;  // this frame's layout ids, sorted
  std::set<int> warned_;
};

}  // namespace kobito::runtime
