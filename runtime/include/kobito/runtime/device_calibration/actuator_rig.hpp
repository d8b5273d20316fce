// The actuator calibration's rig (`kobito calibrate actuator`, docs/prop-drive.md "Calibration"):
// a stage and a camera, the simulated device seen through the synthetic camera or the real stage
// and the V4L2 camera, and the two moves of the procedure: carry the can to a point and let it
// rest, then see where the camera finds it.
#pragma once

#include <filesystem>
#include <glm/vec2.hpp>
#include <memory>
#include <string>

#include "kobito/config/actuator_calibration_def.hpp"
#include "kobito/config/error.hpp"
#include "kobito/config/stage_transform.hpp"
#include "kobito/config/types.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/propdrive/drive.hpp"
#include "kobito/tracking/detector.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/tracker.hpp"

namespace kobito::runtime {

// A stage and a camera on one clock.
class ActuatorRig {
 public:
  virtual ~ActuatorRig() = default;
  virtual StampNs Now() const = 0;
  // One turn of the loop: a step of the calibration's loop passes (ActuatorCalibrationDef::step_s).
  virtual void Advance() = 0;
  // The next camera frame (the simulated one shows where the simulated can is now).
  virtual Result<const tracking::Frame*> NextFrame() = 0;
  virtual propdrive::PropDrive& drive() = 0;
};

// The simulated device mounted at `mount` (the truth the calibration must find) on its bus, driven
// in simulated time and filmed by the synthetic camera of `data`'s tracking folder, stepped every
// def.step_s. Fails when the device does not answer within def.connect_timeout_s.
Result<std::unique_ptr<ActuatorRig>> OpenSimActuatorRig(const PropDriveDef& config,
                                                        const propdrive::Workspace& workspace,
                                                        const WorldDef& world,
                                                        const StageTransform& mount,
                                                        const std::filesystem::path& data,
                                                        const ActuatorCalibrationDef& def);
// The real stage over libusb (first: without a device there is nothing to calibrate) and the V4L2
// `camera`; the same steps and connection timeout.
Result<std::unique_ptr<ActuatorRig>> OpenUsbActuatorRig(const PropDriveDef& config,
                                                        const propdrive::Workspace& workspace,
                                                        const tracking::TrackingConfig& tracking,
                                                        const std::string& camera,
                                                        const ActuatorCalibrationDef& def);

// Carries the can to `p_stage_m` and waits until the stage has been at rest there (def.rest_m,
// def.rest_m_s) for def.settle_s.
// Returns where the stage says it is.
Result<glm::dvec2> MoveTo(ActuatorRig& rig, glm::dvec2 p_stage_m,
                          const ActuatorCalibrationDef& def);

// The can's mean position on the table over def.frames frames taken after `since_ns`, the stage
// held at `p_stage_m`.
Result<glm::dvec2> Observe(ActuatorRig& rig, glm::dvec2 p_stage_m, tracking::TagDetector& detector,
                           tracking::Tracker& tracker, StampNs since_ns,
                           const ActuatorCalibrationDef& def);

}  // namespace kobito::runtime
