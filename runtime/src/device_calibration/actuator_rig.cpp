#include "kobito/runtime/device_calibration/actuator_rig.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <thread>

#include "kobito/propdrive/libusb_transport.hpp"
#include "kobito/propdrive/sim_bus.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/v4l2_source.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

constexpr StampNs kMs = 1'000'000;

// What both rigs share: the drive, the loop's step and the wait for the drive to connect.
class Rig : public ActuatorRig {
 public:
  propdrive::PropDrive& drive() override { return *drive_; }

 protected:
  explicit Rig(const ActuatorCalibrationDef& def)
      : step_ns_(std::llround(def.step_s * 1e9)), connect_timeout_s_(def.connect_timeout_s) {}

  // The device must answer within connect_timeout_s_.
  Result<void> WaitConnected(const PropDriveSettings& s) {
    const StampNs until = Now() + StampNs(connect_timeout_s_ * 1e9);
    while (drive_->Status().state != propdrive::PropDriveState::kConnected) {
      if (Now() > until)
        return Fail(fmt::format("prop drive {:04x}:{:04x}{}", s.vid, s.pid,
                                s.serial.empty() ? "" : " serial " + s.serial),
                    fmt::format("no device answered within {:.0f} s ({}): is the stage plugged "
                                "in and powered?",
                                connect_timeout_s_, StateName(drive_->Status().state)));
      Advance();
    }
    return {};
  }

  std::unique_ptr<propdrive::PropDrive> drive_;
  StampNs step_ns_;
  double connect_timeout_s_;
};

class SimRig final : public Rig {
 public:
  static Result<std::unique_ptr<SimRig>> Create(const PropDriveDef& config,
                                                const propdrive::Workspace& workspace,
                                                const WorldDef& world, const StageTransform& mount,
                                                const std::filesystem::path& data,
                                                const ActuatorCalibrationDef& calibration) {
    auto rig = std::unique_ptr<SimRig>(new SimRig(calibration));
    const std::filesystem::path tracking_toml = data / "tracking" / "tracking.toml";
    auto def = tr::LoadTrackingConfig(tracking_toml, world.can_size_m);
    if (!def) return std::unexpected(def.error());
    auto scene = LoadSyntheticSceneDef(tracking_toml.parent_path() / "synthetic.toml");
    if (!scene) return std::unexpected(scene.error());
    auto renderer =
        tr::SceneRenderer::Create(*def, scene->look, {world.table_size_m.x, world.table_size_m.z});
    if (!renderer) return std::unexpected(renderer.error());
    rig->renderer_ = std::make_unique<tr::SceneRenderer>(std::move(*renderer));
    rig->T_table_camera_ = tr::LookAt(scene->motion.eye_m, scene->motion.target_m);
    rig->can_size_m_ = world.can_size_m;
    SimDeviceDef device = config.sim;
    device.T_table_stage = mount;
    propdrive::SimBusOptions options;
    options.clock = [r = rig.get()] { return r->now_; };
    rig->bus_ = std::make_unique<propdrive::SimPropBus>(device, world.can_mass_kg, options);
    auto drive = propdrive::PropDrive::Start(
        config.drive, workspace, StageTransform{}, rig->bus_->Transport(),
        propdrive::PropDrive::Threading::kCallerSteps, propdrive::StderrPropLog());
    if (!drive) return std::unexpected(drive.error());
    rig->drive_ = std::move(*drive);
    if (auto connected = rig->WaitConnected(config.drive); !connected)
      return std::unexpected(connected.error());
    return rig;
  }

  // The drive talks to the bus, whose clock is this rig's: it goes first.
  ~SimRig() override { drive_.reset(); }
  StampNs Now() const override { return now_; }
  void Advance() override {
    now_ += step_ns_;
    drive_->Step(now_);
  }
  Result<const tr::Frame*> NextFrame() override {
    const propdrive::SimCan can = bus_->can();
    const tr::SceneTruth truth{.T_table_camera = T_table_camera_,
                               .T_table_can = {{can.p_xz_m.x, can_size_m_ / 2, can.p_xz_m.y},
                                               glm::angleAxis(can.yaw_rad, glm::dvec3(0, 1, 0))}};
    frame_.image = renderer_->Render(truth, std::uint64_t(frame_.index) + 1);
    frame_.stamp_ns = now_;
    ++frame_.index;
    return &frame_;
  }

 private:
  explicit SimRig(const ActuatorCalibrationDef& def) : Rig(def) {}
  StampNs now_ = 1'000 * kMs;
  std::unique_ptr<tr::SceneRenderer> renderer_;
  Pose T_table_camera_;
  double can_size_m_ = 0;
  std::unique_ptr<propdrive::SimPropBus> bus_;
  tr::Frame frame_;
};

StampNs SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class UsbRig final : public Rig {
 public:
  // The drive first: without a device there is nothing to calibrate, whatever the camera.
  static Result<std::unique_ptr<UsbRig>> Create(const PropDriveDef& config,
                                                const propdrive::Workspace& workspace,
                                                const tr::TrackingConfig& tracking,
                                                const std::string& camera,
                                                const ActuatorCalibrationDef& calibration) {
    auto rig = std::unique_ptr<UsbRig>(new UsbRig(calibration));
    auto transport = propdrive::OpenLibusbTransport();
    if (!transport) return std::unexpected(transport.error());
    PropDriveSettings settings = config.drive;
    settings.enabled = true;
    auto drive = propdrive::PropDrive::Start(
        settings, workspace, StageTransform{}, std::move(*transport),
        propdrive::PropDrive::Threading::kOwnThread, propdrive::StderrPropLog());
    if (!drive) return std::unexpected(drive.error());
    rig->drive_ = std::move(*drive);
    if (auto connected = rig->WaitConnected(settings); !connected)
      return std::unexpected(connected.error());
    auto source = tr::OpenV4l2Source(camera, tracking.camera, {}, tr::SystemV4l2Device());
    if (!source) return std::unexpected(source.error());
    rig->source_ = std::move(*source);
    return rig;
  }

  StampNs Now() const override { return SteadyNs(); }
  void Advance() override { std::this_thread::sleep_for(std::chrono::nanoseconds(step_ns_)); }
  Result<const tr::Frame*> NextFrame() override {
    for (;;) {
      auto status = source_->Next(frame_);
      if (!status) return std::unexpected(status.error());
      if (*status == tr::SourceStatus::kFrame) return &frame_;
      if (*status == tr::SourceStatus::kEnd) return Fail("camera", "the camera stopped");
    }
  }

 private:
  explicit UsbRig(const ActuatorCalibrationDef& def) : Rig(def) {}
  std::unique_ptr<tr::FrameSource> source_;
  tr::Frame frame_;
};

}  // namespace

Result<std::unique_ptr<ActuatorRig>> OpenSimActuatorRig(const PropDriveDef& config,
                                                        const propdrive::Workspace& workspace,
                                                        const WorldDef& world,
                                                        const StageTransform& mount,
                                                        const std::filesystem::path& data,
                                                        const ActuatorCalibrationDef& def) {
  auto rig = SimRig::Create(config, workspace, world, mount, data, def);
  if (!rig) return std::unexpected(rig.error());
  return std::unique_ptr<ActuatorRig>(std::move(*rig));
}

Result<std::unique_ptr<ActuatorRig>> OpenUsbActuatorRig(const PropDriveDef& config,
                                                        const propdrive::Workspace& workspace,
                                                        const tracking::TrackingConfig& tracking,
                                                        const std::string& camera,
                                                        const ActuatorCalibrationDef& def) {
  auto rig = UsbRig::Create(config, workspace, tracking, camera, def);
  if (!rig) return std::unexpected(rig.error());
  return std::unique_ptr<ActuatorRig>(std::move(*rig));
}

Result<glm::dvec2> MoveTo(ActuatorRig& rig, glm::dvec2 p_stage_m,
                          const ActuatorCalibrationDef& def) {
  const StampNs start = rig.Now();
  std::optional<StampNs> rest_since;
  for (;;) {
    rig.drive().SetTarget({.p_xz_m = p_stage_m, .magnet = true});
    rig.Advance();
    const propdrive::PropTelemetry t = rig.drive().LatestTelemetry();
    if (rig.drive().Status().state != propdrive::PropDriveState::kConnected)
      return Fail("prop drive", "the device was lost during the calibration");
    if (t.faults != 0)
      return Fail("prop drive", fmt::format("the device reports faults 0x{:04x}", t.faults));
    const bool rest = t.valid && t.magnet_on &&
                      glm::length(t.stage_p_xz_m - p_stage_m) < def.rest_m &&
                      glm::length(t.stage_v_xz_m_s) < def.rest_m_s;
    if (!rest)
      rest_since.reset();
    else if (!rest_since)
      rest_since = rig.Now();
    if (rest_since && double(rig.Now() - *rest_since) * 1e-9 >= def.settle_s) return t.stage_p_xz_m;
    if (double(rig.Now() - start) * 1e-9 > def.move_timeout_s)
      return Fail("prop drive",
                  fmt::format("the stage did not reach ({:.3f}, {:.3f}) m within {:.0f} s",
                              p_stage_m.x, p_stage_m.y, def.move_timeout_s));
  }
}

Result<glm::dvec2> Observe(ActuatorRig& rig, glm::dvec2 p_stage_m, tr::TagDetector& detector,
                           tr::Tracker& tracker, StampNs since_ns,
                           const ActuatorCalibrationDef& def) {
  std::vector<tr::TagDetection> found;
  glm::dvec2 sum(0.0);
  int seen = 0, missed = 0;
  while (seen < def.frames) {
    rig.drive().SetTarget({.p_xz_m = p_stage_m, .magnet = true});
    auto frame = rig.NextFrame();
    if (!frame) return std::unexpected(frame.error());
    const tr::TrackOutput& out = tr::TrackFrame(detector, tracker, **frame, found);
    if ((*frame)->stamp_ns < since_ns) continue;
    if (out.T_table_can_measured) {
      sum += glm::dvec2(out.T_table_can_measured->p.x, out.T_table_can_measured->p.z);
      ++seen;
    } else if (++missed > def.max_missed_frames) {
      return Fail("camera", fmt::format("{} frames without {}: is the can on the magnet and in "
                                        "the camera's view?",
                                        missed, out.camera_known ? "the can" : "the table tags"));
    }
  }
  return sum / double(seen);
}

}  // namespace kobito::runtime
