// Synthetic calibration captures: the synthetic scene along a scripted capture motion, rendered
// and run through the tag detector as a technician's capture would be. For `kobito calibrate
// layout --source synthetic` and the tests.
#pragma once

#include <glm/vec2.hpp>
#include <span>
#include <vector>

#include "kobito/calibration/layout_calibration.hpp"
#include "kobito/config/error.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::calibration {

enum class CaptureObject { kCan, kTable };

// The camera and can poses of `def.frames` views. The can: held up `can_distance_m` in front of a
// still camera and turned so the camera sees it from all round, from 20 and 45 degrees above its
// top, rolled by up to 20 degrees. The table: the camera `table_height_m` above it, circling over
// the table and looking at points of it from 30-40 degrees off vertical (the can out of view).
std::vector<tracking::SceneTruth> CaptureMotion(CaptureObject object,
                                                const SyntheticCaptureDef& def,
                                                glm::dvec2 table_size_m);

// Each view rendered through `scene` (its camera, and its table and can layouts as the truth)
// and detected with its detector settings.
Result<std::vector<CaptureFrame>> RenderCapture(const tracking::TrackingConfig& scene,
                                                const SceneLook& look, glm::dvec2 table_size_m,
                                                std::span<const tracking::SceneTruth> views);

}  // namespace kobito::calibration
