// `kobito demo`: the whole installation on the embedded default scene, without a camera. The
// synthetic camera's frames go through the installation's loop (live_loop.hpp): detection ->
// poses -> prop state -> simulation (the tracked can is a kinematic body) -> animation -> the
// Kobito Window, which draws the CG over the very frame the poses came from. The camera sees the
// can where the demo world (demo_world.hpp) has it: held by the scripted visitor who pokes the
// Kobitos with it, dragged with the mouse, or on the table, where the simulated prop drive's magnet
// moves it after the Kobitos' pushes (demo_drive.hpp): the loop closes through the camera.
#include <fmt/format.h>

#include <optional>

#include "commands.hpp"
#include "kobito/runtime/demo_drive.hpp"
#include "kobito/runtime/demo_world.hpp"
#include "kobito/runtime/installation.hpp"
#include "kobito/runtime/live_loop.hpp"
#include "kobito/runtime/partial_file.hpp"
#include "kobito/runtime/pipeline.hpp"
#include "kobito/runtime/stop_signals.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tag_track.hpp"
#include "kobito/tracking/tracker.hpp"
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
  bool no_drive = false;  // the can rests where it is put (no simulated prop drive)
  bool force = false;     // replace existing outputs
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
  auto inst = LoadInstallation(args.config);
  if (!inst) return fail(kExitBadInput, inst.error().message());
  const tr::TrackingDef& def = inst->tracking;
  auto scene = tr::LoadSyntheticSceneDef(inst->def.data.synthetic);
  if (!scene) return fail(kExitBadInput, scene.error().message());
  auto log = OpenLog(*inst);
  if (!log) return fail(kExitBadInput, log.error().message());

  auto source = tr::OpenSyntheticSource(def, *scene, inst->table_top_m(), 0);
  if (!source) return fail(kExitBadInput, source.error().message());
  auto detector = tr::TagDetector::Create(def.detector);
  if (!detector) return fail(kExitBadInput, detector.error().message());
  auto pipeline = Pipeline::Create(inst->sim);
  if (!pipeline) return fail(kExitBadInput, pipeline.error().message());
  const DemoGeometry geometry{inst->table_top_m(), inst->sim.world.can_size_m,
                              inst->sim.character.height_m};
  auto visitor = LoadVisitorDef(inst->def.data.visitor, geometry);
  if (!visitor) return fail(kExitBadInput, visitor.error().message());
  // The demo world: where the can is that the synthetic camera films, moved once per frame
  // before the camera renders it (LiveLoopParts::before_frame).
  DemoWorld demo_world(*visitor, geometry);
  std::unique_ptr<DemoDrive> drive;
  if (!args.no_drive) {
    auto created = DemoDrive::Create(inst->def.data.prop_drive, inst->sim.world,
                                     demo_world.T_table_can(), *pipeline, *log);
    if (!created) return fail(kExitBadInput, created.error().message());
    drive = std::move(*created);
  }
  std::vector<Pose> T_table_kobitos(size_t(pipeline->world().kobito_count()));

  // The window draws when shown, or hidden for a screenshot; --headless without one draws nothing.
  std::optional<KobitoWindow> window;
  if (!args.headless || !args.screenshot.empty()) {
    auto created = OpenInstallationWindow(
        *inst, def.camera, args.headless ? Presentation::kHidden : Presentation::kVisible);
    if (!created) return fail(kExitFailure, created.error().message());
    window = std::move(*created);
  }
  if (StopRequested()) return ReportStopped("kobito demo", "nothing written");
  auto outputs = OpenLoopOutputs(args.record, args.out, def, pipeline->world(), args.force);
  if (!outputs) return fail(kExitBadInput, outputs.error().message());
  std::optional<tr::TagTrackWriter>& recorder = outputs->recorder;
  std::optional<PartialFile>& state_log = outputs->state_log;

  tr::Tracker tracker(def);
  const std::int64_t frames = StepsIn(args.seconds, scene->motion.fps);
  LiveLoop loop({.source_name = "synthetic camera",
                 .real_time = !args.headless,
                 .max_frames = frames,
                 .timing_every_s = inst->def.log.timing_every_s,
                 .display_latency_ms = DisplayLatencyMs(*inst)},
                {.source = source->get(),
                 .detector = &*detector,
                 .tracker = &tracker,
                 .pipeline = &*pipeline,
                 .log = &*log,
                 .can_edge_m = inst->sim.world.can_size_m,
                 .window = window ? &*window : nullptr,
                 .window_shown = window && !args.headless,
                 .recorder = recorder ? &*recorder : nullptr,
                 .state_log = state_log ? &state_log->stream() : nullptr,
                 .before_frame =
                     [&](std::int64_t frame) {
                       // A visitor at the window drags the can with the mouse (button held).
                       if (window && !args.headless)
                         demo_world.SetPointer(window->PointerHeld() ? window->PointerOnTable()
                                                                     : std::nullopt);
                       const sim::World& world = pipeline->world();
                       for (int k = 0; k < world.kobito_count(); ++k)
                         T_table_kobitos[size_t(k)] = world.kobito(k).T_table_body;
                       const double t_s = double(frame) / scene->motion.fps;
                       (*source)->SetCanPose(drive ? drive->Film(demo_world, t_s, T_table_kobitos)
                                                   : demo_world.Update(t_s, T_table_kobitos));
                     },
                 .after_step =
                     [&](const tr::TrackOutput& out) {
                       if (drive) drive->Command(out);
                     }});
  auto ran = loop.Run();
  if (auto finished = outputs->Finish(); !finished)
    return fail(kExitFailure, finished.error().message());
  if (!ran) return fail(kExitFailure, ran.error().message());
  if (!args.screenshot.empty()) {
    if (auto saved = window->SaveScreenshot(args.screenshot); !saved)
      return fail(kExitFailure, saved.error().message());
  }
  if (!args.frame.empty()) {
    const tr::GrayImage& image = loop.last_frame().image;
    if (auto saved = tr::SavePng(args.frame, image.width, image.height, 1, image.pixels); !saved)
      return fail(kExitFailure, saved.error().message());
  }
  const sim::World& world = pipeline->world();
  fmt::print(
      "demo: {} frames, {:.1f} s simulated in {:.1f} s; per frame {:.2f} ms to poses, {:.2f} ms to "
      "draw\n",
      ran->frames, world.time_s(), ran->wall_s, loop.timing().MeanMs(Stage::kPosesReady),
      loop.timing().MeanMs(Stage::kDraw));
  if (loop.timing().count(Stage::kMotionToPhoton) > 0)
    fmt::print(
        "  motion to photon {:.1f} ms (median; the display's {:.1f} ms from the blink test)\n",
        loop.timing().PercentileMs(Stage::kMotionToPhoton, 0.5), *DisplayLatencyMs(*inst));
  for (int k = 0; k < world.kobito_count(); ++k) {
    const KobitoStats& s = pipeline->stats().kobitos()[size_t(k)];
    fmt::print("  kobito {}: walked {:.3f} m, falls {}, stand-ups {}, pushes {}\n", k, s.distance_m,
               s.falls, s.standups, s.pushes);
  }
  if (drive)
    fmt::print("  prop drive (simulated device): {}, yielded {} times\n",
               StateName(drive->drive().Status().state), world.drive(0).yields);
  if (world.resets().kobitos + world.resets().cans > 0)
    fmt::print("  resets after numerical blow-ups: {} Kobitos, {} cans\n", world.resets().kobitos,
               world.resets().cans);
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
  AddConfigOption(*cmd, args->config);
  AddForceOption(*cmd, args->force);
  cmd->callback([args, &exit_code] { exit_code = RunDemo(*args); });
}

}  // namespace kobito::runtime
