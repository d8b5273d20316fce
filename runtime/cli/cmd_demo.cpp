// `kobito demo`: the whole installation on the embedded default scene, without a camera. The
// synthetic camera's frames go through the installation's loop (installation_loop.hpp): detection
// -> poses -> prop state -> simulation (the tracked can is a kinematic body) -> animation -> the
// Kobito Window, which draws the CG over the very frame the poses came from. The camera sees the
// can where the demo world (demo_world.hpp) has it: held by the scripted visitor who pokes the
// Kobitos with it, dragged with the mouse, or on the table, where the simulated prop drive's magnet
// moves it after the Kobitos' pushes (demo_drive.hpp): the loop closes through the camera.
#include <fmt/format.h>

#include <optional>

#include "commands.hpp"
#include "kobito/runtime/demo_drive.hpp"
#include "kobito/runtime/demo_world.hpp"
#include "kobito/runtime/detection_source.hpp"
#include "kobito/runtime/faults.hpp"
#include "kobito/runtime/installation_loop.hpp"
#include "kobito/runtime/output_rule.hpp"
#include "kobito/runtime/stop_signals.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/window/window.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

struct DemoArgs {
  double seconds = 20.0;
  std::string screenshot;
  std::string out;     // state log
  std::string record;  // tag track
  std::string frame;   // the last camera frame, PNG
  std::string config;  // installation.toml; empty: the embedded default
  bool headless = false;
  bool no_drive = false;   // the can rests where it is put (no simulated prop drive)
  bool force = false;      // replace existing outputs
  std::string faults;      // a fault spec (faults.hpp); empty: none
  std::uint64_t seed = 1;  // of the faults' random draws
};

int RunDemo(const DemoArgs& args) {
  const StopSignals stop;
  auto fail = [](int code, const std::string& what) {
    fmt::print(stderr, "kobito demo: {}\n", what);
    return code;
  };
  const OutputFile outputs_asked[] = {{"--out", args.out},
                                      {"--record", args.record},
                                      {"--screenshot", args.screenshot},
                                      {"--frame", args.frame}};
  if (auto ok = CheckOutputFiles(outputs_asked, args.force); !ok)
    return fail(kExitBadInput, ok.error().message());
  std::optional<FaultPlan> plan;
  if (!args.faults.empty()) {
    auto parsed = ParseFaultSpec(args.faults, args.seed);
    if (!parsed) return fail(kExitBadInput, parsed.error().message());
    plan = std::move(*parsed);
  }
  auto inst = LoadInstallation(args.config);
  if (!inst) return fail(kExitBadInput, inst.error().message());
  const tr::TrackingConfig& def = inst->tracking;
  auto scene = LoadSyntheticSceneDef(inst->def.data.synthetic);
  if (!scene) return fail(kExitBadInput, scene.error().message());
  auto log = OpenLog(*inst);
  if (!log) return fail(kExitBadInput, log.error().message());

  auto source = tr::OpenSyntheticSource(def, *scene, inst->table_top_m(), 0);
  if (!source) return fail(kExitBadInput, source.error().message());
  (*source)->EndAfter(StepsIn(args.seconds, scene->motion.fps));
  // With --faults, the camera's frames and the prop drive's bytes go through the injector.
  std::optional<FaultInjector> faults;
  std::optional<FaultyFrameSource> faulty_source;
  std::optional<FaultyDisk> faulty_disk;  // and the log's, the tag track's, the state log's writes
  std::optional<ScopedDiskSeam> disk_seam;
  if (plan) {
    faults.emplace(std::move(*plan), *log);
    faulty_source.emplace(**source, *faults, !args.headless);
    faulty_disk.emplace(*faults);
    disk_seam.emplace(*faulty_disk);
  }
  const DemoGeometry geometry{inst->table_top_m(), inst->sim.world.can_size_m,
                              inst->sim.character.height_m};
  auto visitor = LoadVisitorDef(inst->def.data.visitor, geometry);
  if (!visitor) return fail(kExitBadInput, visitor.error().message());
  // The demo world: where the can is that the synthetic camera films, moved once per frame
  // before the camera renders it (CameraDetections' before_frame).
  DemoWorld demo_world(*visitor, geometry);
  std::unique_ptr<DemoDrive> drive;
  if (!args.no_drive) {
    auto created = DemoDrive::Create(inst->def.data.prop_drive, inst->sim.world,
                                     demo_world.T_table_can(), *log, faults ? &*faults : nullptr);
    if (!created) return fail(kExitBadInput, created.error().message());
    drive = std::move(*created);
  }
  // The window draws when shown, or hidden for a screenshot; --headless without one draws nothing.
  std::optional<window::Presentation> presentation;
  if (!args.headless || !args.screenshot.empty())
    presentation = args.headless ? window::Presentation::kHidden : window::Presentation::kVisible;
  auto installation = InstallationLoop::Open(*inst, *log,
                                             {.record = args.record,
                                              .out = args.out,
                                              .force = args.force,
                                              .window = presentation,
                                              .drive = drive ? &drive->loop() : nullptr});
  if (!installation) return ReportSetupFailure("kobito demo", installation.error());
  Pipeline& pipeline = (*installation)->pipeline();
  window::KobitoWindow* window = (*installation)->window();

  std::vector<Pose> T_table_kobitos(size_t(pipeline.world().kobito_count()));
  auto film = [&](std::int64_t) {
    // A visitor at the window drags the can with the mouse (button held).
    if (window && !args.headless)
      demo_world.SetPointer(window->PointerHeld() ? window->PointerOnTable() : std::nullopt);
    const sim::World& world = pipeline.world();
    for (int k = 0; k < world.kobito_count(); ++k)
      T_table_kobitos[size_t(k)] = world.kobito(k).T_table_body;
    const double t_s = double((*source)->next_stamp_ns()) * 1e-9;
    (*source)->SetCanPose(drive ? drive->Film(demo_world, t_s, T_table_kobitos)
                                : demo_world.Update(t_s, T_table_kobitos));
  };
  CameraDetections camera("synthetic camera",
                          faulty_source ? static_cast<tr::FrameSource&>(*faulty_source) : **source,
                          (*installation)->detector(), film);
  auto inject = [&](const FrameResult& result) -> Result<void> {
    const propdrive::PropDriveStatus status =
        drive ? drive->drive().Status() : propdrive::PropDriveStatus{};
    faults->AfterFrame(result.track, pipeline, drive ? &status : nullptr, &*faulty_disk);
    return {};
  };
  auto ran = (*installation)
                 ->Run(camera, {.real_time = !args.headless},
                       faults ? std::function<Result<void>(const FrameResult&)>(inject) : nullptr);
  if (!ran) return fail(kExitFailure, ran.error().message());
  if (!args.screenshot.empty()) {
    if (auto saved = window->SaveScreenshot(args.screenshot); !saved)
      return fail(kExitFailure, saved.error().message());
  }
  if (!args.frame.empty()) {
    const tr::GrayImage& image = camera.last_frame().image;
    if (auto saved = tr::SavePng(args.frame, image.width, image.height, 1, image.pixels); !saved)
      return fail(kExitFailure, saved.error().message());
  }
  const sim::World& world = pipeline.world();
  const TimingStats& timing = (*installation)->timing();
  fmt::print(
      "demo: {} frames, {:.1f} s simulated in {:.1f} s; per frame {:.2f} ms to poses, {:.2f} ms to "
      "draw\n",
      ran->frames, world.time_s(), ran->wall_s, timing.MeanMs(Stage::kPosesReady),
      timing.MeanMs(Stage::kDraw));
  if (timing.count(Stage::kMotionToPhoton) > 0)
    fmt::print(
        "  motion to photon {:.1f} ms (median; the display's {:.1f} ms from the blink test)\n",
        timing.PercentileMs(Stage::kMotionToPhoton, 0.5), *DisplayLatencyMs(*inst));
  for (int k = 0; k < world.kobito_count(); ++k) {
    const KobitoStats& s = pipeline.stats().kobitos()[size_t(k)];
    fmt::print("  kobito {}: walked {:.3f} m, falls {}, stand-ups {}, pushes {}\n", k, s.distance_m,
               s.falls, s.standups, s.pushes);
  }
  if (drive)
    fmt::print("  prop drive (simulated device): {}, yielded {} times\n",
               StateName(drive->drive().Status().state), world.drive(0).yields);
  if (world.resets().kobitos + world.resets().cans > 0)
    fmt::print("  resets after numerical blow-ups: {} Kobitos, {} cans\n", world.resets().kobitos,
               world.resets().cans);
  if (const std::string lost = (*installation)->DiskLoss(); !lost.empty()) {
    log->Warn("not written, the disk was full: {}", lost);
    fmt::print("  not written, the disk was full: {}\n", lost);
  }
  if (faults) {
    const std::string summary = faults->Summary();
    log->Info("faults injected/recovered: {}", summary);
    fmt::print("  faults injected/recovered: {}\n", summary);
    fmt::print(
        "  frames more than 1 s apart with no injected outage: {} (stream), {} (wall clock)\n",
        faults->unexplained_gaps(), faults->unexplained_wall_gaps());
  }
  if (!args.screenshot.empty()) fmt::print("screenshot: {}\n", args.screenshot);
  if (ran->end == LoopEnd::kInterrupted)
    return ReportStopped("kobito demo", "its outputs end at the last frame it took");
  return kExitOk;
}

}  // namespace

void AddDemoCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "The installation on the embedded synthetic scene (no camera needed)");
  cmd->add_option("--seconds", args->seconds, "How long to run")->check(RunSeconds());
  cmd->add_option("--screenshot", args->screenshot, "Write the last frame as PNG");
  cmd->add_option("--out", args->out, "Write the state log (JSON Lines)");
  cmd->add_option("--record", args->record,
                  "Record the tag detections as a tag track (for kobito replay)");
  cmd->add_option("--frame", args->frame,
                  "Write the last camera frame (the synthetic camera's, without CG) as PNG");
  cmd->add_flag("--headless", args->headless,
                "No visible window (a --screenshot is drawn off screen); runs as fast as it can");
  cmd->add_flag("--no-drive", args->no_drive,
                "Without the simulated prop drive: the can stays where it is put");
  cmd->add_option("--faults", args->faults,
                  "Inject faults while running (docs/faults.md), e.g. "
                  "'camera-unplug:every=60s,for=3s;garbage:p=0.01'");
  cmd->add_option("--seed", args->seed, "Seed of the injected faults' random draws")
      ->check(SeedRange());
  AddConfigOption(*cmd, args->config);
  AddForceOption(*cmd, args->force);
  cmd->callback([args, &exit_code] { exit_code = RunDemo(*args); });
}

}  // namespace kobito::runtime
