// `kobito replay TRACK... --out DIR [--headless] [--frames-every N]`: recorded tag tracks through
// poses -> sim -> animation (frame_loop.hpp), each writing its state log and summary.json (into
// DIR for one track, into DIR/<track's name> for several, so that CI pays the start-up once); the
// Kobito Window shows it at the recorded speed when there is a display, and every N-th frame can
// be kept as PNG. The state log is byte for byte what the live run (kobito demo --record) wrote,
// and two replays give identical state logs, in one process or two.
#include <fmt/format.h>

#include <cstdlib>
#include <expected>
#include <optional>
#include <vector>

#include "commands.hpp"
#include "kobito/config/durable_file.hpp"
#include "kobito/config/json_writer.hpp"
#include "kobito/runtime/detection_source.hpp"
#include "kobito/runtime/frame_loop.hpp"
#include "kobito/runtime/installation.hpp"
#include "kobito/runtime/output_rule.hpp"
#include "kobito/runtime/pipeline.hpp"
#include "kobito/runtime/state_log.hpp"
#include "kobito/runtime/stop_signals.hpp"
#include "kobito/tracking/tag_track.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

struct ReplayArgs {
  std::vector<std::string> tracks;
  std::string out_dir;
  std::string config;
  bool headless = false;
  int frames_every = 0;
  bool force = false;  // replace existing outputs in the folder
};

using json::Json;
using json::Rounded;

Json Percentiles(const TimingStats& t, Stage s) {
  return {{"p50", Rounded(t.PercentileMs(s, 0.5), 3)},
          {"p90", Rounded(t.PercentileMs(s, 0.9), 3)},
          {"p99", Rounded(t.PercentileMs(s, 0.99), 3)}};
}

// Figures rounded to what they mean (mm, 0.1 mm, ms, 0.001 px).
Result<std::string> Summary(const Pipeline& p, const tr::TagTrack& track, const FrameLoopResult& r,
                            const TimingStats& timing) {
  const sim::World& w = p.world();
  const double duration_s =
      track.frames.empty()
          ? 0.0
          : double(track.frames.back().stamp_ns - track.frames.front().stamp_ns) * 1e-9;
  Json kobitos = Json::array();
  for (int i = 0; i < w.kobito_count(); ++i) {
    const KobitoStats& s = p.stats().kobitos()[size_t(i)];
    kobitos.push_back({{"id", i},
                       {"distance_m", Rounded(s.distance_m, 4)},
                       {"falls", s.falls},
                       {"standups", s.standups},
                       {"pushes", s.pushes}});
  }
  // Per-stage times of the stages that ran; "frame_ms" is a frame's time to its poses.
  Json stages = Json::object();
  for (int s = 0; s < kStageCount; ++s)
    if (timing.count(Stage(s)) > 0)
      stages[std::string(StageName(Stage(s)))] = Percentiles(timing, Stage(s));
  auto text = json::Write({{"frames", r.frames},
                           {"duration_s", Rounded(duration_s, 3)},
                           {"ticks", w.tick()},
                           {"kobitos", std::move(kobitos)},
                           {"resets", {{"kobitos", w.resets().kobitos}, {"cans", w.resets().cans}}},
                           {"can_travel_m", Rounded(p.stats().can_travel_m(), 4)},
                           {"max_can_reprojection_error_px", Rounded(p.max_can_err_px(), 3)},
                           {"frame_ms", Percentiles(timing, Stage::kPosesReady)},
                           {"stage_ms", std::move(stages)}},
                          {.layout = json::Layout::kPretty});
  if (!text) return Fail("summary.json: " + text.error().where, text.error().what);
  return *text + "\n";
}

bool HaveDisplay() {
  for (const char* var : {"DISPLAY", "WAYLAND_DISPLAY"})
    if (const char* v = std::getenv(var); v && *v) return true;
  return false;
}

void PrintFail(const std::string& what) { fmt::print(stderr, "kobito replay: {}\n", what); }

// One track, read and checked: what it replays into and what it writes there.
struct ReplayJob {
  std::string file;
  tr::TagTrack track;
  std::filesystem::path dir;
};

// Reads each track and checks its outputs before any is replayed: bad input costs no work.
Result<std::vector<ReplayJob>> PrepareJobs(const ReplayArgs& args) {
  std::vector<ReplayJob> jobs;
  for (const std::string& file : args.tracks) {
    auto track = tr::ReadTagTrack(file);
    if (!track) return std::unexpected(track.error());
    if (track->warning) fmt::print(stderr, "kobito replay: warning: {}\n", *track->warning);
    if (track->frames.empty())
      return Fail(file, "no frames to replay (the track holds only its header)");
    std::filesystem::path dir = args.out_dir;
    if (args.tracks.size() > 1) {
      dir /= std::filesystem::path(file).stem();
      for (const ReplayJob& other : jobs)
        if (other.dir == dir)
          return Fail(file, fmt::format("its outputs would go to {}, as {}'s do: tracks replayed "
                                        "together need different names",
                                        dir.string(), other.file));
    }
    // What goes into the folder: the state log, the summary and the kept frames.
    std::vector<std::string> outputs = {"state.jsonl", "summary.json"};
    if (args.frames_every > 0)
      for (size_t i = 0; i < track->frames.size(); i += size_t(args.frames_every))
        outputs.push_back(fmt::format("frames/{:06}.png", track->frames[i].frame));
    if (auto ok = CheckOutputFolder("--out", dir, outputs, args.force); !ok)
      return std::unexpected(ok.error());
    jobs.push_back({file, std::move(*track), std::move(dir)});
  }
  return jobs;
}

// Replays one track into its folder: the frames replayed (0 when a stop came before it began).
// The error's code says whether it was the input (the track's models, the scene) or the run.
struct ReplayFailure {
  int code;
  std::string what;
};
std::expected<std::int64_t, ReplayFailure> ReplayOne(const Installation& inst,
                                                     const ReplayArgs& args, const ReplayJob& job,
                                                     bool shown) {
  auto bad = [](const Error& e) {
    return std::unexpected(ReplayFailure{kExitBadInput, e.message()});
  };
  auto failed = [](const Error& e) {
    return std::unexpected(ReplayFailure{kExitFailure, e.message()});
  };
  const tr::TagTrack& track = job.track;
  auto recorded = tr::WithRecordedModels(inst.tracking, track.header);
  if (!recorded) return bad(recorded.error());
  auto pipeline = Pipeline::Create(inst.sim);
  if (!pipeline) return bad(pipeline.error());
  std::optional<window::KobitoWindow> window;
  std::optional<tr::SceneRenderer> background;
  if (shown || args.frames_every > 0) {
    auto scene = LoadSyntheticSceneDef(inst.def.data.synthetic);
    if (!scene) return bad(scene.error());
    auto renderer = tr::SceneRenderer::Create(*recorded, scene->look, inst.table_top_m());
    if (!renderer) return bad(renderer.error());
    background.emplace(std::move(*renderer));
    auto created = OpenInstallationWindow(
        inst, recorded->camera,
        shown ? window::Presentation::kVisible : window::Presentation::kHidden);
    if (!created) return failed(created.error());
    window = std::move(*created);
  }

  if (StopRequested()) return 0;
  const std::filesystem::path& dir = job.dir;
  const std::filesystem::path frames_dir = dir / "frames";
  std::error_code ec;
  std::filesystem::create_directories(args.frames_every > 0 ? frames_dir : dir, ec);
  if (ec)
    return std::unexpected(
        ReplayFailure{kExitBadInput,
                      fmt::format("{}: cannot create the folder: {}", dir.string(), ec.message())});
  auto state_log = PartialFile::Create(dir / "state.jsonl", "the state log");
  if (!state_log) return bad(state_log.error());
  auto header = StateLogHeader("demo", pipeline->world(), 0);
  if (!header) return bad(header.error());
  state_log->stream() << *header << '\n';

  Logger log(LogLevel::kWarn);  // console only, warnings: a replay's results are its files
  std::optional<WindowSink> window_sink;
  if (window)
    window_sink.emplace(*window, WindowSinkOptions{.shown = shown,
                                                   .can_size_m = inst.sim.world.can_size_m,
                                                   .background = &*background,
                                                   .png_every = args.frames_every,
                                                   .png_dir = frames_dir});
  TrackDetections source(job.file, track);
  tr::Tracker tracker(*recorded);
  // A replay is a tool: a state-log line it cannot write ends it.
  FrameLoop loop({.real_time = shown, .timing_every_s = 0, .tool = true}, source, tracker,
                 &*pipeline, log,
                 {.window = window_sink ? &*window_sink : nullptr, .state_log = &*state_log});
  auto replayed = loop.Run();
  if (!replayed) return failed(replayed.error());
  if (auto committed = state_log->Commit(); !committed) return failed(committed.error());
  const std::filesystem::path summary = dir / "summary.json";
  auto summary_text = Summary(*pipeline, track, *replayed, loop.timing());
  if (!summary_text) return failed(summary_text.error());
  if (auto written = WriteFileAtomically(summary, *summary_text, "the summary"); !written)
    return failed(written.error());

  const double sim_s = pipeline->world().time_s();
  fmt::print("replay: {}{} frames, {:.1f} s simulated in {:.2f} s ({:.1f}x real time)\n",
             args.tracks.size() > 1 ? job.file + ": " : "", replayed->frames, sim_s,
             replayed->wall_s, sim_s / std::max(replayed->wall_s, 1e-9));
  if (replayed->frames < std::int64_t(track.frames.size()) && !StopRequested())
    fmt::print("  stopped when the window was closed, after {} of {} frames\n", replayed->frames,
               track.frames.size());
  fmt::print("state log: {}\nsummary: {}\n", state_log->target().string(), summary.string());
  if (args.frames_every > 0)
    fmt::print("frames: {} PNG in {}\n", window_sink ? window_sink->pngs() : 0,
               frames_dir.string());
  return replayed->frames;
}

int RunReplay(const ReplayArgs& args) {
  const StopSignals stop;
  auto inst = LoadInstallation(args.config);
  if (!inst) return PrintFail(inst.error().message()), kExitBadInput;
  auto jobs = PrepareJobs(args);
  if (!jobs) return PrintFail(jobs.error().message()), kExitBadInput;
  const bool shown = !args.headless && HaveDisplay();
  if (!args.headless && !shown)
    fmt::print(stderr, "kobito replay: no display ($DISPLAY is not set); replaying headless\n");
  // Stopped (Ctrl-C, SIGTERM) before track i began.
  auto stopped_before = [&](size_t i) {
    return ReportStopped(
        "kobito replay",
        i == 0 ? "nothing written" : fmt::format("{} of {} tracks replayed", i, jobs->size()));
  };
  for (size_t i = 0; i < jobs->size(); ++i) {
    if (StopRequested()) return stopped_before(i);
    const ReplayJob& job = (*jobs)[i];
    auto done = ReplayOne(*inst, args, job, shown);
    if (done && StopRequested()) {
      if (*done == 0) return stopped_before(i);
      return ReportStopped("kobito replay", fmt::format("{} outputs hold the first {} of {} frames",
                                                        jobs->size() > 1 ? job.file + "'s" : "its",
                                                        *done, job.track.frames.size()));
    }
    if (done) continue;
    PrintFail(done.error().what);
    if (i > 0)
      fmt::print(stderr, "kobito replay: {} of {} tracks replayed before it\n", i, jobs->size());
    return done.error().code;
  }
  return kExitOk;
}

}  // namespace

void AddReplayCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "Replay a tag track through sim and animation; shown in the Kobito Window if there is a "
      "display");
  cmd->add_option("tracks", args->tracks,
                  "Tag tracks (kobito demo --record, kobito track --record), replayed in turn")
      ->required();
  cmd->add_option("--out", args->out_dir,
                  "Folder for state.jsonl and summary.json (for several tracks, a folder each in "
                  "it, named after the track)")
      ->required();
  cmd->add_flag("--headless", args->headless,
                "No window: replay as fast as possible (the window plays at the recorded speed)");
  cmd->add_option("--frames-every", args->frames_every,
                  "Also write every N-th frame as PNG into OUT/frames/ (drawn off screen when "
                  "--headless)")
      ->check(CLI::PositiveNumber);
  AddConfigOption(*cmd, args->config);
  AddForceOption(*cmd, args->force);
  cmd->callback([args, &exit_code] { exit_code = RunReplay(*args); });
}

}  // namespace kobito::runtime
