// `kobito track`: the tracker on a camera, a video or image folder, the synthetic scene or a
// recorded tag track; writes the pose log (shared/DESIGN.md), optionally records a tag track and
// the detection log (docs/tracking.md), and prints per-second rates, tag counts and reprojection
// errors.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "commands.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/config/durable_file.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/runtime/detection_source.hpp"
#include "kobito/runtime/frame_loop.hpp"
#include "kobito/runtime/frame_timing.hpp"
#include "kobito/runtime/logger.hpp"
#include "kobito/runtime/output_rule.hpp"
#include "kobito/runtime/stop_signals.hpp"
#include "kobito/tracking/detection_log.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/pose_log.hpp"
#include "kobito/tracking/tag_track.hpp"
#include "kobito/tracking/tracker.hpp"
#include "kobito/tracking/v4l2_source.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

struct TrackArgs {
  std::string source;
  std::string config;
  std::string record;
  std::string out;
  std::string detections;  // the detection log; "-": stdout
  int frames = 0;          // 0: until the source ends
  bool force = false;      // replace existing outputs
  bool print_config = false;
};

// Per-second figures for the console.
struct Second {
  int frames = 0, table_frames = 0, can_frames = 0, tracked = 0;
  double table_tags = 0, table_err = 0, can_tags = 0, can_err = 0;
  bool held = false;  // at the last frame

  void Add(const tr::TrackOutput& out) {
    ++frames;
    tracked += out.prop.tracked ? 1 : 0;
    if (out.camera_held != held) table_frames = 0, table_tags = table_err = 0;  // since then
    held = out.camera_held;
    if (out.table) ++table_frames, table_tags += out.table->tags, table_err += out.table->err_px;
    if (out.can) ++can_frames, can_tags += out.can->tags, can_err += out.can->err_px;
  }
  std::string Line(double wall_s, double elapsed_s) const {
    auto mean = [](double sum, int n) { return n ? sum / n : 0.0; };
    const std::string tags = fmt::format("{:4.1f} tags, {:.2f} px", mean(table_tags, table_frames),
                                         mean(table_err, table_frames));
    const std::string table = !held              ? tags
                              : table_frames > 0 ? "held, checked: " + tags
                                                 : std::string("held");
    return fmt::format(
        "{:6.1f} s: {:5.1f} frames/s | table {} | can {:4.1f} tags, {:.2f} px, tracked {:3.0f}%",
        elapsed_s, frames / wall_s, table, mean(can_tags, can_frames), mean(can_err, can_frames),
        100.0 * tracked / std::max(frames, 1));
  }
};

int RunTrack(const TrackArgs& args) {
  const StopSignals stop;
  auto fail = [](int code, const std::string& what) {
    fmt::print(stderr, "kobito track: {}\n", what);
    return code;
  };
  if (args.print_config) {
    auto world = LoadWorldDef(DefaultDataDir() / "world.toml");
    if (!world) return fail(kExitBadInput, world.error().message());
    auto text = tr::EffectiveTrackingConfig(TrackingConfigFile(args.config), world->can_size_m);
    if (!text) return fail(kExitBadInput, text.error().message());
    fmt::print("{}", *text);
    return kExitOk;
  }
  if (args.source.empty()) return fail(kExitBadInput, "--source is required");
  const bool detections_to_stdout = args.detections == "-";
  const OutputFile outputs[] = {{"--out", args.out},
                                {"--record", args.record},
                                {"--detections", detections_to_stdout ? "" : args.detections}};
  if (auto ok = CheckOutputFiles(outputs, args.force); !ok)
    return fail(kExitBadInput, ok.error().message());
  // With the detection log on stdout, the console's lines go to stderr.
  std::FILE* console = detections_to_stdout ? stderr : stdout;
  auto loaded = LoadTrackingConfig(args.config);
  if (!loaded) return fail(kExitBadInput, loaded.error().message());
  const std::filesystem::path& config = loaded->file;
  const WorldDef& world = loaded->world;
  tr::TrackingConfig& def = loaded->def;
  const glm::dvec2 table_top{world.table_size_m.x, world.table_size_m.z};

  // The source: live frames through the detector, or a recorded track straight to the tracker.
  std::unique_ptr<tr::FrameSource> source;
  std::optional<tr::TagTrack> replay;
  int frames = args.frames;
  const std::string& s = args.source;
  if (s == "synthetic") {
    auto scene = LoadSyntheticSceneDef(SyntheticSceneFile(config));
    if (!scene) return fail(kExitBadInput, scene.error().message());
    auto opened = tr::OpenSyntheticSource(def, *scene, table_top, SteadyNowNs());
    if (!opened) return fail(kExitBadInput, opened.error().message());
    source = std::move(*opened);
    if (frames == 0) frames = scene->track_frames;  // the scene never ends by itself
  } else if (s.starts_with("v4l2:")) {
    auto opened = tr::OpenV4l2Source(s.substr(5), def.camera, {}, tr::SystemV4l2Device());
    if (!opened) return fail(kExitFailure, opened.error().message());
    source = std::move(*opened);
  } else if (s.starts_with("file:")) {
    auto opened = tr::OpenFileSource(s.substr(5), def.camera, def.image_folder_fps);
    if (!opened) return fail(kExitBadInput, opened.error().message());
    source = std::move(*opened);
  } else if (s.starts_with("track:")) {
    auto track = tr::ReadTagTrack(s.substr(6));
    if (!track) return fail(kExitBadInput, track.error().message());
    if (track->warning) fmt::print(stderr, "kobito track: warning: {}\n", *track->warning);
    auto recorded = tr::WithRecordedModels(def, track->header);
    if (!recorded) return fail(kExitBadInput, recorded.error().message());
    def = std::move(*recorded);
    replay = std::move(*track);
  } else {
    return fail(kExitBadInput,
                fmt::format("unknown source '{}' (expected synthetic, v4l2:/dev/videoN, "
                            "file:PATH or track:PATH)",
                            s));
  }

  if (StopRequested()) return ReportStopped("kobito track", "nothing written");
  std::optional<tr::TagTrackWriter> writer;
  if (!args.record.empty()) {
    auto created = tr::TagTrackWriter::Create(args.record, tr::HeaderFor(def), args.force);
    if (!created) return fail(kExitBadInput, created.error().message());
    writer = std::move(*created);
  }
  std::optional<PartialFile> log, detections_file;
  if (!args.out.empty()) {
    auto created = PartialFile::Create(args.out, "the pose log");
    if (!created) return fail(kExitBadInput, created.error().message());
    log.emplace(std::move(*created));
  }
  if (!args.detections.empty() && !detections_to_stdout) {
    auto created = PartialFile::Create(args.detections, "the detection log");
    if (!created) return fail(kExitBadInput, created.error().message());
    detections_file.emplace(std::move(*created));
  }
  std::FILE* detections_out = detections_to_stdout ? stdout : nullptr;

  auto detector = tr::TagDetector::Create(def.detector);
  if (!detector) return fail(kExitBadInput, detector.error().message());
  tr::Tracker tracker(def);
  Logger console_log(LogLevel::kWarn);  // warnings: a layout tag seen twice in a frame
  std::optional<StampNs> first_stamp;
  Second second;
  const auto wall_start = std::chrono::steady_clock::now();
  auto second_start = wall_start;
  int done = 0;
  std::vector<double> truth_err_mm;

  // After the recorder: the frame's detection-log line (with the regions of its pass, if
  // known), its pose-log line (a NaN refused, naming the frame: the run ends) and its figures.
  auto emit = [&](const FrameResult& result) -> Result<void> {
    const tr::TagTrackFrame& f = *result.input.detections;
    const tr::TrackOutput& out = result.track;
    if (!first_stamp) first_stamp = out.stamp_ns;
    const double t_s = double(out.stamp_ns - *first_stamp) * 1e-9;
    if (detections_file || detections_out) {
      auto line = tr::DetectionLogLine(f, t_s, result.input.regions);
      if (!line) return std::unexpected(line.error());
      if (detections_file) detections_file->stream() << *line << '\n';
      if (detections_out) fmt::print(detections_out, "{}\n", *line);
    }
    if (log) {
      auto line = tr::PoseLogLine(out, t_s, result.input.truth);
      if (!line) return std::unexpected(line.error());
      log->stream() << *line << '\n';
    }
    if (result.input.truth && out.T_table_can_measured)
      truth_err_mm.push_back(
          1000 * glm::length(out.T_table_can_measured->p - result.input.truth->T_table_can.p));
    second.Add(out);
    ++done;
    const auto now = std::chrono::steady_clock::now();
    const double wall_s = std::chrono::duration<double>(now - second_start).count();
    if (wall_s >= 1.0) {
      fmt::print(console, "{}\n",
                 second.Line(wall_s, std::chrono::duration<double>(now - wall_start).count()));
      std::fflush(console);
      second = {};
      second_start = now;
    }
    return {};
  };

  // Live frames through the detector, or a recorded track straight to the tracker (--record
  // then keeps the replayed detections: a copy of the track, cut at --frames). Ctrl-C or SIGTERM
  // ends the run like the end of the source (stop_signals.hpp).
  std::optional<CameraDetections> camera;
  std::optional<TrackDetections> recorded;
  if (replay)
    recorded.emplace(s.substr(6), *replay, /*regions=*/detections_file || detections_out);
  else
    camera.emplace(s, *source, *detector);
  DetectionSource& detections = camera ? static_cast<DetectionSource&>(*camera) : *recorded;
  FrameLoop loop({.max_frames = frames, .timing_every_s = 0, .tool = true}, detections, tracker,
                 nullptr, console_log, {.recorder = writer ? &*writer : nullptr, .command = emit});
  if (auto ran = loop.Run(); !ran) return fail(kExitFailure, ran.error().message());

  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const double last_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - second_start).count();
  if (second.frames > 0) fmt::print(console, "{}\n", second.Line(std::max(last_s, 1e-9), wall_s));
  fmt::print(console, "{} frames in {:.1f} s ({:.1f} frames/s)\n", done, wall_s,
             done / std::max(wall_s, 1e-9));
  if (!truth_err_mm.empty()) {
    std::ranges::sort(truth_err_mm);
    fmt::print(
        console,
        "can vs ground truth: {} frames measured, position error median {:.3f} mm, p95 {:.3f} mm\n",
        truth_err_mm.size(), truth_err_mm[truth_err_mm.size() / 2],
        truth_err_mm[std::min(truth_err_mm.size() - 1, truth_err_mm.size() * 95 / 100)]);
  }
  for (std::optional<PartialFile>* file : {&log, &detections_file})
    if (*file)
      if (auto committed = (*file)->Commit(); !committed)
        return fail(kExitFailure, committed.error().message());
  if (writer) {
    if (auto closed = writer->Close(); !closed) return fail(kExitFailure, closed.error().message());
    if (writer->frames() == 0)
      fmt::print(console, "no frames recorded: {} not written\n", args.record);
  }
  if (StopRequested())
    return ReportStopped("kobito track", "its outputs end at the last frame it tracked");
  return kExitOk;
}

}  // namespace

void AddTrackCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<TrackArgs>();
  CLI::App* cmd = app.add_subcommand("track", "track the table and the can from AprilTags");
  cmd->add_option("--source", args->source,
                  "synthetic | v4l2:/dev/videoN | file:VIDEO_OR_IMAGE_FOLDER | track:TAG_TRACK "
                  "(required but with --print-config)");
  cmd->add_flag("--print-config", args->print_config,
                "print the effective tracking config (--config over the defaults) as TOML, exit");
  cmd->add_option("--config", args->config,
                  "tracking.toml (default: the data folder's tracking/tracking.toml)");
  cmd->add_option("--record", args->record,
                  "record a tag track to this file; with track:X, the replayed detections");
  cmd->add_option("--out", args->out, "write the pose log (JSON Lines) here");
  cmd->add_option("--detections", args->detections,
                  "write every frame's tag detections (JSON Lines) here; - for stdout (the "
                  "console's lines then go to stderr)");
  cmd->add_option("--frames", args->frames,
                  "stop after N frames (default: the source's end; synthetic: "
                  "tracking/synthetic.toml track_frames)")
      ->check(CLI::NonNegativeNumber);
  AddForceOption(*cmd, args->force);
  cmd->callback([args, &exit_code] { exit_code = RunTrack(*args); });
}

}  // namespace kobito::runtime
