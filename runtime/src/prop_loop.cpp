#include "kobito/runtime/prop_loop.hpp"

#include <algorithm>

#include "kobito/runtime/frame_loop.hpp"
#include "kobito/runtime/frame_timing.hpp"

namespace kobito::runtime {

PropLoop::PropLoop(std::unique_ptr<propdrive::PropDrive> drive,
                   const propdrive::Workspace& workspace, std::function<StampNs()> now_ns)
    : drive_(std::move(drive)),
      reach_{workspace.min_xz_m, workspace.max_xz_m},
      now_ns_(std::move(now_ns)) {}

void PropLoop::Command(const FrameResult& result) {
  const tracking::PropState& prop = result.track.prop;
  if (!prop.tracked) {
    drive_->ClearTarget();  // nothing to follow: brake, release the magnet
    return;
  }
  // Yielded, the view is the tracked can and the magnet is off: the stage stays under the can
  // and can take it again the moment the drive does.
  const sim::DriveView& d = result.pipeline->world().drive(0);
  const StampNs age_ns = now_ns_() - result.track.stamp_ns;
  drive_->SetTarget({.p_xz_m = {d.T_table_can.p.x, d.T_table_can.p.z},
                     .magnet = d.has_target(),
                     .tracking_age_s = prop.unseen_s + std::max(0.0, double(age_ns) * 1e-9)});
}

propdrive::PropLog LoggerPropLog(Logger& log) {
  return [&log](std::string_view line) { log.Info("prop drive: {}", line); };
}

Result<std::unique_ptr<PropLoop>> StartLivePropLoop(const std::filesystem::path& prop_drive_file,
                                                    const WorldDef& world,
                                                    const std::optional<Pose>& T_table_stage,
                                                    Logger& log,
                                                    const PropTransportOpener& open_transport) {
  auto config = LoadPropDriveDef(prop_drive_file);
  if (!config) return std::unexpected(config.error());
  auto workspace = propdrive::WorkspaceFromTable(world.table_size_m, config->drive.margin_m);
  if (!workspace) return std::unexpected(workspace.error());
  if (!T_table_stage) {
    log.Info(
        "prop drive: no stage-to-table transform (the site calibration's [actuator], from kobito "
        "calibrate actuator); running visual-only");
    return nullptr;
  }
  std::unique_ptr<propdrive::PropTransport> transport;
  if (config->drive.enabled) {
    auto opened = open_transport();
    if (!opened) {
      log.Info("prop drive: {}; running visual-only", opened.error().message());
      return nullptr;
    }
    transport = std::move(*opened);
  }
  auto drive = propdrive::PropDrive::Start(
      config->drive, *workspace, StageTransform::FromPose(*T_table_stage), std::move(transport),
      propdrive::PropDrive::Threading::kOwnThread, LoggerPropLog(log));
  if (!drive) return std::unexpected(drive.error());
  return std::make_unique<PropLoop>(std::move(*drive), *workspace, SteadyNowNs);
}

}  // namespace kobito::runtime
