#include "kobito/runtime/tag_reporter.hpp"

#include <algorithm>

namespace kobito::runtime {

void RepeatedTagReporter::Observe(std::span<const tracking::TagDetection> detections,
                                  std::int64_t frame, Logger& log) {
  ids_.clear();
  for (const tracking::TagDetection& d : detections)
    if (def_->table.Find(d.id) || def_->can.Find(d.id)) ids_.push_back(d.id);
  std::ranges::sort(ids_);
  for (auto at = ids_.begin(); at != ids_.end();) {
    const auto end = std::ranges::upper_bound(at, ids_.end(), *at);
    const int id = *at;
    const auto count = end - at;
    at = end;
    if (count < 2 || !warned_.insert(id).second) continue;
    log.Warn(
        "tag {} of the {} layout seen {} times in frame {}: a tag printed twice, or another "
        "object with the same id in view? Only its most reliable detection is used (warned once "
        "per tag)",
        id, def_->table.Find(id) ? def_->table.name : def_->can.name, count, frame);
  }
}

}  // namespace kobito::runtime
