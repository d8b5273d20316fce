// `kobito demo`: the whole installation on the embedded default scene, without a camera. The
// synthetic camera's frames go through the real pipeline: detection -> poses -> prop state ->
// simulation (the tracked can is a kinematic body) -> animation -> the Kobito Window, which draws
// the CG over the very frame the poses came from.
#include <fmt/format.h>

#include <chrono>
#include <fstream>
#include <optional>

#include "commands.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/runtime/kobito_poses.hpp"
#include "kobito/runtime/kobito_window.hpp"
#include "kobito/runtime/sim_data.hpp"
#include "kobito/runtime/sim_stats.hpp"
#include "kobito/runtime/state_log.hpp"
#include "kobito/sim/scenario.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/projection.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tracker.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

struct DemoArgs {
  double seconds = 20.0;
  std::string screenshot;
  std::string out;  // state log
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
  auto demo = sim->scenarios.Find("demo");
  if (!demo) return fail(kExitBadInput, demo.error().message());
  auto run = sim::ScenarioRun::Create(sim->world, sim->character, sim->scenarios, **demo, {});
  if (!run) return fail(kExitBadInput, run.error().message());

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
  std::ofstream log;
  const std::string partial = args.out + ".partial";
  if (!args.out.empty()) {
    log.open(partial, std::ios::binary | std::ios::trunc);
    if (!log) return fail(kExitBadInput, fmt::format("{}: cannot write the state log", args.out));
    log << StateLogHeader("demo", run->world(), 0) << '\n';
  }

  sim::World& world = run->mutable_world();
  tr::Tracker tracker(*def);
  KobitoPoses poses(sim->animation);
  SimStats stats;
  std::vector<KobitoDraw> draws(size_t(world.kobito_count()));
  tr::Frame frame;
  std::vector<tr::TagDetection> found;
  Pose can_target = world.can(0).T_table_can;
  const int ticks_per_frame = std::max(1, int(std::lround(sim->world.tick_hz / scene->motion.fps)));
  const auto frames = std::int64_t(std::llround(args.seconds * scene->motion.fps));
  const auto start = std::chrono::steady_clock::now();
  double poses_ms = 0, draw_ms = 0;
  for (std::int64_t i = 0; i < frames; ++i) {
    auto status = (*source)->Next(frame);
    if (!status) return fail(kExitFailure, status.error().message());
    if (*status != tr::SourceStatus::kFrame) continue;
    const auto t0 = std::chrono::steady_clock::now();
    const tr::TrackOutput& out = tr::TrackFrame(*detector, tracker, frame, found);
    // The tracked can moves the kinematic can over this frame's ticks.
    const Pose from = can_target;
    if (out.prop.ever_seen) can_target = out.prop.T_table_can;
    for (int k = 0; k < ticks_per_frame; ++k) {
      const double f = double(k + 1) / ticks_per_frame;
      world.SetCanTarget(0,
                         {glm::mix(from.p, can_target.p, f), glm::slerp(from.q, can_target.q, f)});
      world.Tick();
      poses.Update(world);
      stats.Observe(world);
      if (log.is_open()) log << StateLogLine(world, poses) << '\n';
    }
    const auto t1 = std::chrono::steady_clock::now();
    poses_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    if (window && out.camera_known) {
      for (int k = 0; k < world.kobito_count(); ++k)
        draws[size_t(k)] = {world.kobito(k).T_table_body, &poses.pose(k), k};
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
  fmt::print(
      "demo: {} frames, {:.1f} s simulated in {:.1f} s; per frame {:.2f} ms to poses, {:.2f} ms to "
      "draw\n",
      frames, world.time_s(), wall_s, poses_ms / double(std::max<std::int64_t>(frames, 1)),
      draw_ms / double(std::max<std::int64_t>(frames, 1)));
  for (int k = 0; k < world.kobito_count(); ++k) {
    const KobitoStats& s = stats.kobitos()[size_t(k)];
    fmt::print("  kobito {}: walked {:.3f} m, falls {}, stand-ups {}, pushes {}\n", k, s.distance_m,
               s.falls, s.standups, s.pushes);
  }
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
  cmd->add_flag("--headless", args->headless,
                "No visible window (a --screenshot is drawn off screen)");
  cmd->callback([args, &exit_code] { exit_code = RunDemo(*args); });
}

}  // namespace kobito::runtime
