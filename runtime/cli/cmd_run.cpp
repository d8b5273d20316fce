// `kobito run --config FILE`: the installation on its V4L2 camera, through the same loop as
// `kobito demo` (installation_loop.hpp), until the window is closed, Escape, Ctrl-C or SIGTERM. A
// camera missing at the start is an error naming it; one lost later is logged and reopened while
// the window stays up. The prop drive's stage moves the can after the Kobitos' pushes
// (prop_loop.hpp); without it the run is visual-only.
#include <fmt/format.h>

#include <optional>

#include "commands.hpp"
#include "kobito/runtime/detection_source.hpp"
#include "kobito/runtime/installation_loop.hpp"
#include "kobito/runtime/output_rule.hpp"
#include "kobito/runtime/prop_loop.hpp"
#include "kobito/runtime/stop_signals.hpp"
#include "kobito/tracking/v4l2_source.hpp"
#include "kobito/window/window.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

struct RunArgs {
  std::string config;
  std::string device;  // overrides camera.device
  double seconds = 0;  // 0: until stopped
  std::string out;     // state log
  std::string record;  // tag track
  bool headless = false;
  bool no_drive = false;  // visual-only: do not look for the prop drive
  bool force = false;     // replace existing outputs
};

int RunRun(const RunArgs& args) {
  const StopSignals stop;
  auto fail = [](int code, const std::string& what) {
    fmt::print(stderr, "kobito run: {}\n", what);
    return code;
  };
  const OutputFile outputs_asked[] = {{"--out", args.out}, {"--record", args.record}};
  if (auto ok = CheckOutputFiles(outputs_asked, args.force); !ok)
    return fail(kExitBadInput, ok.error().message());
  auto inst = LoadInstallation(args.config);
  if (!inst) return fail(kExitBadInput, inst.error().message());
  const tr::TrackingConfig& def = inst->tracking;
  const CameraDeviceDef& camera = inst->def.camera;
  if (camera.size_px.x != def.camera.width_px || camera.size_px.y != def.camera.height_px)
    return fail(
        kExitBadInput,
        fmt::format("{}: {}x{}, but the camera model of {} is {}x{} (its intrinsics hold "
                    "for that size only)",
                    camera.size_where, camera.size_px.x, camera.size_px.y,
                    inst->def.data.tracking.string(), def.camera.width_px, def.camera.height_px));
  auto log = OpenLog(*inst);
  if (!log) return fail(kExitBadInput, log.error().message());

  // The camera first: without it nothing else is worth opening (a fullscreen window least),
  // and it must be the camera the site file calibrated.
  const std::string device = args.device.empty() ? camera.device : args.device;
  std::unique_ptr<tr::V4l2Device> v4l2 = tr::SystemV4l2Device();
  auto identity = tr::QueryV4l2Identity(device, *v4l2);
  if (!identity) {
    log->Error("{}", identity.error().message());
    return kExitFailure;
  }
  if (auto same = CheckLiveCamera(*inst, *identity); !same)
    return fail(kExitBadInput, fmt::format("{}: {}", device, same.error().message()));
  auto source = tr::OpenV4l2Source(device, def.camera, {.fps = camera.fps}, std::move(v4l2));
  if (!source) {
    log->Error("{}", source.error().message());
    return kExitFailure;
  }
  log->Info("camera {}: '{}'{}, {}x{}, {} frames/s asked", device, identity->card,
            identity->serial.empty() ? "" : fmt::format(" (serial {})", identity->serial),
            camera.size_px.x, camera.size_px.y, camera.fps);
  std::unique_ptr<PropLoop> prop;
  if (!args.no_drive) {
    // Where the stage is on the table: the site calibration's [actuator] (kobito calibrate
    // actuator); without it the run is visual-only.
    std::optional<Pose> T_table_stage;
    if (inst->site && inst->site->actuator) T_table_stage = inst->site->actuator->T_table_stage;
    auto started =
        StartLivePropLoop(inst->def.data.prop_drive, inst->sim.world, T_table_stage, *log);
    if (!started) return fail(kExitBadInput, started.error().message());
    prop = std::move(*started);
  }
  auto installation = InstallationLoop::Open(
      *inst, *log,
      {.record = args.record,
       .out = args.out,
       .force = args.force,
       .window = args.headless ? std::nullopt : std::optional(window::Presentation::kVisible),
       .drive = prop.get()});
  if (!installation) return ReportSetupFailure("kobito run", installation.error());
  CameraDetections detections(device, **source, (*installation)->detector());
  auto ran = (*installation)->Run(detections, {.max_seconds = args.seconds});
  if (!ran) {
    log->Error("{}", ran.error().message());
    return kExitFailure;
  }
  const Pipeline& pipeline = (*installation)->pipeline();
  log->Info(
      "run: {} frames in {:.1f} s, {:.1f} s simulated{}", ran->frames, ran->wall_s,
      pipeline.world().time_s(),
      ran->end == LoopEnd::kInterrupted ? fmt::format("; stopped by {}", StopSignalName()) : "");
  if (const std::string lost = (*installation)->DiskLoss(); !lost.empty())
    log->Warn("not written, the disk was full: {}", lost);
  // A signal is how a run is meant to end (a systemd stop, Ctrl-C): exit 0, its outputs finished.
  return kExitOk;
}

}  // namespace

void AddRunCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand(
      "run", "The installation on its camera (V4L2), until the window is closed or Ctrl-C");
  AddConfigOption(*cmd, args->config);
  cmd->add_option("--device", args->device,
                  "V4L2 camera, e.g. /dev/video2 (default: the config's)");
  cmd->add_option("--seconds", args->seconds, "Stop after this long (default: run until stopped)")
      ->check(RunSeconds());
  cmd->add_option("--out", args->out, "Write the state log (JSON Lines)");
  cmd->add_option("--record", args->record, "Record the tag detections as a tag track");
  cmd->add_flag("--headless", args->headless, "No window (tracking, sim and animation only)");
  cmd->add_flag("--no-drive", args->no_drive,
                "Visual-only: do not look for the prop drive (prop_drive.toml)");
  AddForceOption(*cmd, args->force);
  cmd->callback([args, &exit_code] { exit_code = RunRun(*args); });
}

}  // namespace kobito::runtime
