// `kobito replay TRACK --out DIR [--headless] [--frames-every N]`: a recorded tag track through
// poses -> sim -> animation (replay.hpp), writing the state log and summary.json; the Kobito
// Window shows it at the recorded speed when there is a display, and every N-th frame can be kept
// as PNG. The state log is byte for byte what the live run (kobito demo --record) wrote, and two
// replays give identical state logs.
#include <fmt/format.h>

#include <cstdlib>
#include <optional>

#include "commands.hpp"
#include "kobito/runtime/installation.hpp"
#include "kobito/runtime/partial_file.hpp"
#include "kobito/runtime/pipeline.hpp"
#include "kobito/runtime/replay.hpp"
#include "kobito/runtime/state_log.hpp"
#include "kobito/runtime/stop_signals.hpp"
#include "kobito/tracking/tag_track.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

struct ReplayArgs {
  std::string track;
  std::string out_dir;
  std::string config;
  bool headless = false;
  int frames_every = 0;
};

std::string Percentiles(const TimingStats& t, Stage s) {
  return fmt::format("{{\"p50\": {:.3f}, \"p90\": {:.3f}, \"p99\": {:.3f}}}",
                     t.PercentileMs(s, 0.5), t.PercentileMs(s, 0.9), t.PercentileMs(s, 0.99));
}

std::string Summary(const Pipeline& p, const tr::TagTrack& track, const ReplayResult& r) {
  const sim::World& w = p.world();
  const double duration_s =
      track.frames.empty()
          ? 0.0
          : double(track.frames.back().stamp_ns - track.frames.front().stamp_ns) * 1e-9;
  std::string kobitos;
  for (int i = 0; i < w.kobito_count(); ++i) {
    const KobitoStats& s = p.stats().kobitos()[size_t(i)];
    kobitos += fmt::format(
        "{}\n    {{\"id\": {}, \"distance_m\": {:.4f}, \"falls\": {}, \"standups\": {}, "
        "\"pushes\": {}}}",
        i ? "," : "", i, s.distance_m, s.falls, s.standups, s.pushes);
  }
  // Per-stage times of the stages that ran; "frame_ms" is a frame's time to its poses.
  std::string stages;
  for (int s = 0; s < kStageCount; ++s) {
    if (r.timing.count(Stage(s)) == 0) continue;
    stages += fmt::format("{}\n    \"{}\": {}", stages.empty() ? "" : ",", StageName(Stage(s)),
                          Percentiles(r.timing, Stage(s)));
  }
  return fmt::format(
      "{{\n  \"frames\": {},\n  \"duration_s\": {:.3f},\n  \"ticks\": {},\n  \"kobitos\": [{}\n  "
      "],\n"
      "  \"resets\": {{\"kobitos\": {}, \"cans\": {}}},\n  \"can_travel_m\": {:.4f},\n  "
      "\"max_can_reprojection_error_px\": {:.3f},\n"
      "  \"frame_ms\": {},\n  \"stage_ms\": {{{}\n  }}\n}}\n",
      r.frames, duration_s, w.tick(), kobitos, w.resets().kobitos, w.resets().cans,
      p.stats().can_travel_m(), p.max_can_err_px(), Percentiles(r.timing, Stage::kPosesReady),
      stages);
}

bool HaveDisplay() {
  for (const char* var : {"DISPLAY", "WAYLAND_DISPLAY"})
    if (const char* v = std::getenv(var); v && *v) return true;
  return false;
}

int RunReplay(const ReplayArgs& args) {
  const StopSignals stop;
  auto fail = [](int code, const std::string& what) {
    fmt::print(stderr, "kobito replay: {}\n", what);
    return code;
  };
  // --out DIR is made if missing; what goes into it is checked like any output, before any work.
  const std::filesystem::path dir = args.out_dir, frames_dir = dir / "frames";
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
    return fail(kExitBadInput, fmt::format("--out {}: is a file; give a folder", dir.string()));
  const OutputFile outputs[] = {{"--out", dir / "state.jsonl"}, {"--out", dir / "summary.json"}};
  if (std::filesystem::is_directory(dir, ec))
    if (auto ok = CheckOutputFiles(outputs); !ok) return fail(kExitBadInput, ok.error().message());
  auto inst = LoadInstallation(args.config);
  if (!inst) return fail(kExitBadInput, inst.error().message());
  auto track = tr::ReadTagTrack(args.track);
  if (!track) return fail(kExitBadInput, track.error().message());
  if (track->warning) fmt::print(stderr, "kobito replay: warning: {}\n", *track->warning);
  if (track->frames.empty())
    return fail(
        kExitBadInput,
        fmt::format("{}: no frames to replay (the track holds only its header)", args.track));
  auto recorded = tr::WithRecordedModels(inst->tracking, track->header);
  if (!recorded) return fail(kExitBadInput, recorded.error().message());
  auto pipeline = Pipeline::Create(inst->sim);
  if (!pipeline) return fail(kExitBadInput, pipeline.error().message());

  const bool shown = !args.headless && HaveDisplay();
  if (!args.headless && !shown)
    fmt::print(stderr, "kobito replay: no display ($DISPLAY is not set); replaying headless\n");
  std::optional<KobitoWindow> window;
  std::optional<tr::SceneRenderer> background;
  if (shown || args.frames_every > 0) {
    auto scene = tr::LoadSyntheticSceneDef(inst->def.data.synthetic);
    if (!scene) return fail(kExitBadInput, scene.error().message());
    auto renderer = tr::SceneRenderer::Create(*recorded, scene->look, inst->table_top_m());
    if (!renderer) return fail(kExitBadInput, renderer.error().message());
    background.emplace(std::move(*renderer));
    auto created = OpenInstallationWindow(*inst, recorded->camera,
                                          shown ? Presentation::kVisible : Presentation::kHidden);
    if (!created) return fail(kExitFailure, created.error().message());
    window = std::move(*created);
  }

  if (StopRequested()) return ReportStopped("kobito replay", "nothing written");
  std::filesystem::create_directories(args.frames_every > 0 ? frames_dir : dir, ec);
  if (ec)
    return fail(kExitBadInput,
                fmt::format("{}: cannot create the folder: {}", dir.string(), ec.message()));
  auto state_log = PartialFile::Create(dir / "state.jsonl", "the state log");
  if (!state_log) return fail(kExitBadInput, state_log.error().message());
  state_log->stream() << StateLogHeader("demo", pipeline->world(), 0) << '\n';

  Logger log;  // console only: a replay's results are its files
  auto replayed = ReplayTrack(*track, *recorded, *pipeline,
                              {.state_log = &state_log->stream(),
                               .log = &log,
                               .can_edge_m = inst->sim.world.can_size_m,
                               .window = window ? &*window : nullptr,
                               .window_shown = shown,
                               .background = background ? &*background : nullptr,
                               .frames_every = args.frames_every,
                               .frames_dir = frames_dir});
  if (!replayed) return fail(kExitFailure, replayed.error().message());
  if (auto committed = state_log->Commit(); !committed)
    return fail(kExitFailure, committed.error().message());
  const std::filesystem::path summary = dir / "summary.json";
  if (auto written =
          WriteFileAtomically(summary, Summary(*pipeline, *track, *replayed), "the summary");
      !written)
    return fail(kExitFailure, written.error().message());

  const double sim_s = pipeline->world().time_s();
  fmt::print("replay: {} frames, {:.1f} s simulated in {:.2f} s ({:.1f}x real time)\n",
             replayed->frames, sim_s, replayed->wall_s, sim_s / std::max(replayed->wall_s, 1e-9));
  if (replayed->frames < std::int64_t(track->frames.size()) && !StopRequested())
    fmt::print("  stopped when the window was closed, after {} of {} frames\n", replayed->frames,
               track->frames.size());
  fmt::print("state log: {}\nsummary: {}\n", state_log->target().string(), summary.string());
  if (args.frames_every > 0)
    fmt::print("frames: {} PNG in {}\n", replayed->pngs, frames_dir.string());
  if (StopRequested())
    return ReportStopped("kobito replay", fmt::format("its outputs hold the first {} of {} frames",
                                                      replayed->frames, track->frames.size()));
  return kExitOk;
}

}  // namespace

void AddReplayCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "Replay a tag track through sim and animation; shown in the Kobito Window if there is a "
      "display");
  cmd->add_option("track", args->track, "Tag track (kobito demo --record, kobito track --record)")
      ->required();
  cmd->add_option("--out", args->out_dir, "Folder for state.jsonl and summary.json")->required();
  cmd->add_flag("--headless", args->headless,
                "No window: replay as fast as possible (the window plays at the recorded speed)");
  cmd->add_option("--frames-every", args->frames_every,
                  "Also write every N-th frame as PNG into OUT/frames/ (drawn off screen when "
                  "--headless)")
      ->check(CLI::PositiveNumber);
  AddConfigOption(*cmd, args->config);
  cmd->callback([args, &exit_code] { exit_code = RunReplay(*args); });
}

}  // namespace kobito::runtime
