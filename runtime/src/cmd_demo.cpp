// `kobito demo`: the whole installation on the embedded default scene, without a camera. The
// synthetic camera's frames go through the real pipeline: detection -> poses -> prop state ->
// simulation (the tracked can is a kinematic body) -> animation -> the Kobito Window, which draws
// the CG over the very frame the poses came from. The camera sees the can where the demo world
// (demo_world.hpp) has it: resting, or held by the scripted visitor who pokes the Kobitos with it.
#include <fmt/format.h>

#include <chrono>
#include <fstream>
#include <optional>

#include "commands.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/runtime/demo_world.hpp"
#include "kobito/runtime/kobito_window.hpp"
#include "kobito/runtime/pipeline.hpp"
#include "kobito/runtime/sim_data.hpp"
#include "kobito/runtime/state_log.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/projection.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tag_track.hpp"
#include "kobito/tracking/tracker.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

struct DemoArgs {
  double seconds = 20.0;
  std::string screenshot;
  std::string out;     // state log
  std::string record;  // tag track
  std::string frame;   // the last camera frame, PNG
  bool headless = false;
};

int RunDemo(const DemoArgs& args) {
  auto fail = [](int code, const std::string& what) {
    fmt::print(stderr, "kobito demo: {}\n", what);
    return code;
  };
  const std::filesystem::path data = DefaultDataDir();
  auto sim = LoadSimData(data);
  if (!sim) return fail(kExitBadInput, sim.error().message());
  const std::filesystem::path tracking_toml = data / "tracking" / "tracking.toml";
  auto def = tr::LoadTrackingDef(tracking_toml, sim->world.can_size_m);
  if (!def) return fail(kExitBadInput, def.error().message());
  auto scene = tr::LoadSyntheticSceneDef(tracking_toml.parent_path() / "synthetic.toml");
  if (!scene) return fail(kExitBadInput, scene.error().message());
  const glm::dvec2 table_top{sim->world.table_size_m.x, sim->world.table_size_m.z};
  auto source = tr::OpenSyntheticSource(*def, *scene, table_top, 0);
  if (!source) return fail(kExitBadInput, source.error().message());
  auto detector = tr::TagDetector::Create(def->detector);
  if (!detector) return fail(kExitBadInput, detector.error().message());
  auto pipeline = Pipeline::Create(*sim);
  if (!pipeline) return fail(kExitBadInput, pipeline.error().message());
  const DemoGeometry geometry{table_top, sim->world.can_size_m, sim->character.height_m};
  auto visitor = LoadVisitorDef(data / "visitor.toml", geometry);
  if (!visitor) return fail(kExitBadInput, visitor.error().message());
  DemoWorld demo_world(*visitor, geometry);

  // The window draws when shown, or hidden for a screenshot; --headless without one draws nothing.
  std::optional<KobitoWindow> window;
  if (!args.headless || !args.screenshot.empty()) {
    auto settings = LoadWindowSettings(data / "window.toml");
    if (!settings) return fail(kExitBadInput, settings.error().message());
    auto created =
        KobitoWindow::Create(*settings, def->camera, sim->animation.model, table_top,
                             args.headless ? Presentation::kHidden : Presentation::kVisible);
    if (!created) return fail(kExitFailure, created.error().message());
    window = std::move(*created);
  }
  std::optional<tr::TagTrackWriter> recorder;
  if (!args.record.empty()) {
    auto created = tr::TagTrackWriter::Create(args.record, tr::HeaderFor(*def));
    if (!created) return fail(kExitBadInput, created.error().message());
    recorder = std::move(*created);
  }
  std::ofstream log;
  const std::string partial = args.out + ".partial";
  if (!args.out.empty()) {
    log.open(partial, std::ios::binary | std::ios::trunc);
    if (!log) return fail(kExitBadInput, fmt::format("{}: cannot write the state log", args.out));
    log << StateLogHeader("demo", pipeline->world(), 0) << '\n';
  }

  tr::Tracker tracker(*def);
  std::vector<KobitoDraw> draws(size_t(pipeline->world().kobito_count()));
  std::vector<Pose> T_table_kobitos(draws.size());
  tr::Frame frame;
  std::vector<tr::TagDetection> found;
  const auto frames = std::int64_t(std::llround(args.seconds * scene->motion.fps));
  const auto start = std::chrono::steady_clock::now();
  double poses_ms = 0, draw_ms = 0;
  for (std::int64_t i = 0; i < frames; ++i) {
    const sim::World& world = pipeline->world();
    // The demo world moves the can (the visitor, the pointer) before the camera sees it.
    for (int k = 0; k < world.kobito_count(); ++k)
      T_table_kobitos[size_t(k)] = world.kobito(k).T_table_body;
    (*source)->SetCanPose(demo_world.Update(double(i) / scene->motion.fps, T_table_kobitos));
    auto status = (*source)->Next(frame);
    if (!status) return fail(kExitFailure, status.error().message());
    if (*status != tr::SourceStatus::kFrame) continue;
    const auto t0 = std::chrono::steady_clock::now();
    const tr::TrackOutput& out = tr::TrackFrame(*detector, tracker, frame, found);
    if (recorder) {
      auto appended = recorder->Append({.frame = frame.index,
                                        .stamp_ns = frame.stamp_ns,
                                        .width_px = frame.image.width,
                                        .height_px = frame.image.height,
                                        .full_frame = out.full_frame,
                                        .detections = found});
      if (!appended) return fail(kExitFailure, appended.error().message());
    }
    pipeline->Step(out, log.is_open() ? &log : nullptr);
    const auto t1 = std::chrono::steady_clock::now();
    poses_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    if (window && out.camera_known) {
      for (int k = 0; k < world.kobito_count(); ++k)
        draws[size_t(k)] = {world.kobito(k).T_table_body, &pipeline->poses().pose(k), k};
      window->Draw({.frame = View(frame.image),
                    .T_camera_table = tr::Inverse(out.T_table_camera),
                    .T_table_can = out.prop.T_table_can,
                    .can_edge_m = sim->world.can_size_m,
                    .can_present = out.prop.tracked,
                    .kobitos = draws});
      draw_ms +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
      if (!args.headless && window->PollEvents()) break;
    }
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (log.is_open()) {
    log.close();
    std::filesystem::rename(partial, args.out);
  }
  if (!args.screenshot.empty()) {
    if (auto saved = window->SaveScreenshot(args.screenshot); !saved)
      return fail(kExitFailure, saved.error().message());
  }
  if (!args.frame.empty()) {
    const tr::GrayImage& image = frame.image;
    if (auto saved = tr::SavePng(args.frame, image.width, image.height, 1, image.pixels); !saved)
      return fail(kExitFailure, saved.error().message());
  }
  const sim::World& world = pipeline->world();
  fmt::print(
      "demo: {} frames, {:.1f} s simulated in {:.1f} s; per frame {:.2f} ms to poses, {:.2f} ms to "
      "draw\n",
      frames, world.time_s(), wall_s, poses_ms / double(std::max<std::int64_t>(frames, 1)),
      draw_ms / double(std::max<std::int64_t>(frames, 1)));
  for (int k = 0; k < world.kobito_count(); ++k) {
    const KobitoStats& s = pipeline->stats().kobitos()[size_t(k)];
    fmt::print("  kobito {}: walked {:.3f} m, falls {}, stand-ups {}, pushes {}\n", k, s.distance_m,
               s.falls, s.standups, s.pushes);
  }
  if (world.resets().kobitos + world.resets().cans > 0)
    fmt::print("  resets after numerical blow-ups: {} Kobitos, {} cans\n", world.resets().kobitos,
               world.resets().cans);
  if (!args.screenshot.empty()) fmt::print("screenshot: {}\n", args.screenshot);
  return kExitOk;
}

}  // namespace

void AddDemoCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "The installation on the embedded synthetic scene (no camera needed)");
  cmd->add_option("--seconds", args->seconds, "How long to run")->check(CLI::PositiveNumber);
  cmd->add_option("--screenshot", args->screenshot, "Write the last frame as PNG");
  cmd->add_option("--out", args->out, "Write the state log (JSON Lines)");
  cmd->add_option("--record", args->record,
                  "Record the tag detections as a tag track (for kobito replay)");
  cmd->add_option("--frame", args->frame,
                  "Write the last camera frame (the synthetic camera's, without CG) as PNG");
  cmd->add_flag("--headless", args->headless,
                "No visible window (a --screenshot is drawn off screen)");
  cmd->callback([args, &exit_code] { exit_code = RunDemo(*args); });
}

}  // namespace kobito::runtime
