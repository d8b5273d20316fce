// The tracker's pose log (`kobito track --out`), JSON Lines as shared/DESIGN.md specifies: one
// object per camera frame, `can` = T_table_can (the prop state, at the frame's exposure; its
// `measured` the raw measurement when there is one), `camera` = T_table_camera,
// `truth` only for the synthetic source. Written by the JSON writer
// (kobito/config/json_writer.hpp): numbers in their shortest exact form, so equal poses give equal
// bytes; a NaN or infinity is refused with an error naming the frame and the field ("the pose log:
// frame 12: can.q[0]: not a finite number (nan)").
#pragma once

#include <optional>
#include <string>

#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tracker.hpp"

namespace kobito::tracking {

// One line, without the newline; `t_s` is the time since the first frame.
Result<std::string> PoseLogLine(const TrackOutput& out, double t_s,
                                const std::optional<SceneTruth>& truth);

}  // namespace kobito::tracking
