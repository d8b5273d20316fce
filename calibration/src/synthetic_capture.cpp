#include "kobito/calibration/synthetic_capture.hpp"

#include <cmath>
#include <glm/gtx/quaternion.hpp>
#include <numbers>

#include "kobito/tracking/detector.hpp"

namespace kobito::calibration {

std::vector<tracking::SceneTruth> CaptureMotion(CaptureObject object,
                                                const SyntheticCaptureDef& def,
                                                glm::dvec2 table_size_m) {
  constexpr double kTau = 2 * std::numbers::pi;
  std::vector<tracking::SceneTruth> views;
  for (int k = 0; k < def.frames; ++k) {
    const double turn = kTau * k / def.frames;
    tracking::SceneTruth v;
    if (object == CaptureObject::kCan) {
      // The camera stands still, looking a little down over the table.
      const glm::dvec3 eye(0, 0.35, 0.5);
      v.T_table_camera = tracking::LookAt(eye, {0, 0.2, 0});
      const glm::dvec3 centre =
          eye + def.can_distance_m * (v.T_table_camera.q * glm::dvec3(0, 0, 1));
      // Seen from azimuth `turn` and elevation 20 or 45 deg in the can's frame, then rolled.
      const double elevation = glm::radians(k % 2 ? 45.0 : 20.0);
      const glm::dvec3 to_camera_can(std::cos(elevation) * std::sin(turn), std::sin(elevation),
                                     std::cos(elevation) * std::cos(turn));
      const glm::dvec3 to_camera = glm::normalize(eye - centre);
      const double roll = glm::radians(20.0) * std::sin(1.3 * k);
      v.T_table_can = {centre, glm::normalize(glm::angleAxis(roll, to_camera) *
                                              glm::rotation(to_camera_can, to_camera))};
    } else {
      const glm::dvec3 target(0.25 * table_size_m.x * std::cos(turn), 0,
                              0.3 * table_size_m.y * std::sin(turn));
      const double off_vertical = glm::radians(k % 2 ? 40.0 : 30.0);
      const double heading = 1.7 * k;
      const glm::dvec3 eye =
          target + def.table_height_m * glm::dvec3(std::tan(off_vertical) * std::cos(heading), 1,
                                                   std::tan(off_vertical) * std::sin(heading));
      v.T_table_camera = tracking::LookAt(eye, target);
      // The can behind the camera, out of view.
      v.T_table_can = {eye + glm::normalize(eye - target), glm::dquat(1, 0, 0, 0)};
    }
    views.push_back(v);
  }
  return views;
}

Result<std::vector<CaptureFrame>> RenderCapture(const tracking::TrackingConfig& scene,
                                                const SceneLook& look, glm::dvec2 table_size_m,
                                                std::span<const tracking::SceneTruth> views) {
  auto renderer = tracking::SceneRenderer::Create(scene, look, table_size_m);
  if (!renderer) return std::unexpected(renderer.error());
  auto detector = tracking::TagDetector::Create(scene.detector);
  if (!detector) return std::unexpected(detector.error());
  std::vector<CaptureFrame> frames;
  for (size_t k = 0; k < views.size(); ++k) {
    const tracking::GrayImage image = renderer->Render(views[k], k + 1);
    frames.push_back({std::int64_t(k), detector->Detect(image)});
  }
  return frames;
}

}  // namespace kobito::calibration
