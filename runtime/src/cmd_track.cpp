// `kobito track`: the tracker on a camera, a video or image folder, the synthetic scene or a
// recorded tag track; writes the pose log (shared/DESIGN.md), optionally records a tag track,
// and prints per-second rates, tag counts and reprojection errors.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "commands.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/runtime/frame_timing.hpp"
#include "kobito/runtime/partial_file.hpp"
#include "kobito/runtime/stop_signals.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/pose_log.hpp"
#include "kobito/tracking/tag_track.hpp"
#include "kobito/tracking/tracker.hpp"
#include "kobito/tracking/v4l2_source.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

constexpr int kSyntheticDefaultFrames = 300;  // the synthetic scene never ends by itself
constexpr double kFileFps = 30.0;             // image folders carry no timestamps

struct TrackArgs {
  std::string source;
  std::string config;
  std::string record;
  std::string out;
  int frames = 0;  // 0: until the source ends
};

// Per-second figures for the console.
struct Second {
  int frames = 0, table_frames = 0, can_frames = 0, tracked = 0;
  double table_tags = 0, table_err = 0, can_tags = 0, can_err = 0;

  void Add(const tr::TrackOutput& out) {
    ++frames;
    tracked += out.prop.tracked ? 1 : 0;
    if (out.table) ++table_frames, table_tags += out.table->tags, table_err += out.table->err_px;
    if (out.can) ++can_frames, can_tags += out.can->tags, can_err += out.can->err_px;
  }
  std::string Line(double wall_s, double elapsed_s) const {
    auto mean = [](double sum, int n) { return n ? sum / n : 0.0; };
    return fmt::format(
        "{:6.1f} s: {:5.1f} frames/s | table {:4.1f} tags, {:.2f} px | can {:4.1f} tags, "
        "{:.2f} px, tracked {:3.0f}%",
        elapsed_s, frames / wall_s, mean(table_tags, table_frames), mean(table_err, table_frames),
        mean(can_tags, can_frames), mean(can_err, can_frames),
        100.0 * tracked / std::max(frames, 1));
  }
};

int RunTrack(const TrackArgs& args) {
  const StopSignals stop;
  auto fail = [](int code, const std::string& what) {
    fmt::print(stderr, "kobito track: {}\n", what);
    return code;
  };
  const OutputFile outputs[] = {{"--out", args.out}, {"--record", args.record}};
  if (auto ok = CheckOutputFiles(outputs); !ok) return fail(kExitBadInput, ok.error().message());
  auto loaded = LoadTrackingConfig(args.config);
  if (!loaded) return fail(kExitBadInput, loaded.error().message());
  const std::filesystem::path& config = loaded->file;
  const WorldDef& world = loaded->world;
  tr::TrackingDef& def = loaded->def;
  const glm::dvec2 table_top{world.table_size_m.x, world.table_size_m.z};

  // The source: live frames through the detector, or a recorded track straight to the tracker.
  std::unique_ptr<tr::FrameSource> source;
  std::optional<tr::TagTrack> replay;
  int frames = args.frames;
  const std::string& s = args.source;
  if (s == "synthetic") {
    auto scene = tr::LoadSyntheticSceneDef(config.parent_path() / "synthetic.toml");
    if (!scene) return fail(kExitBadInput, scene.error().message());
    auto opened = tr::OpenSyntheticSource(def, *scene, table_top, SteadyNowNs());
    if (!opened) return fail(kExitBadInput, opened.error().message());
    source = std::move(*opened);
    if (frames == 0) frames = kSyntheticDefaultFrames;
  } else if (s.starts_with("v4l2:")) {
    auto opened = tr::OpenV4l2Source(s.substr(5), def.camera, {}, tr::SystemV4l2Device());
    if (!opened) return fail(kExitFailure, opened.error().message());
    source = std::move(*opened);
  } else if (s.starts_with("file:")) {
    auto opened = tr::OpenFileSource(s.substr(5), def.camera, kFileFps);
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
    auto created = tr::TagTrackWriter::Create(args.record, tr::HeaderFor(def));
    if (!created) return fail(kExitBadInput, created.error().message());
    writer = std::move(*created);
  }
  std::optional<PartialFile> log;
  if (!args.out.empty()) {
    auto created = PartialFile::Create(args.out, "the pose log");
    if (!created) return fail(kExitBadInput, created.error().message());
    log.emplace(std::move(*created));
  }

  auto detector = tr::TagDetector::Create(def.detector);
  if (!detector) return fail(kExitBadInput, detector.error().message());
  tr::Tracker tracker(def);
  tr::Frame frame;
  std::vector<tr::TagDetection> found;
  std::optional<StampNs> first_stamp;
  Second second;
  const auto wall_start = std::chrono::steady_clock::now();
  auto second_start = wall_start;
  int done = 0;
  std::vector<double> truth_err_mm;

  auto emit = [&](const tr::TrackOutput& out, const std::optional<tr::SceneTruth>& truth) {
    if (!first_stamp) first_stamp = out.stamp_ns;
    if (log)
      log->stream() << tr::PoseLogLine(out, double(out.stamp_ns - *first_stamp) * 1e-9, truth)
                    << '\n';
    if (truth && out.T_table_can_measured)
      truth_err_mm.push_back(1000 *
                             glm::length(out.T_table_can_measured->p - truth->T_table_can.p));
    second.Add(out);
    ++done;
    const auto now = std::chrono::steady_clock::now();
    const double wall_s = std::chrono::duration<double>(now - second_start).count();
    if (wall_s >= 1.0) {
      fmt::print("{}\n",
                 second.Line(wall_s, std::chrono::duration<double>(now - wall_start).count()));
      std::fflush(stdout);
      second = {};
      second_start = now;
    }
  };

  // Ctrl-C or SIGTERM ends the run like the end of the source (stop_signals.hpp).
  auto record = [&](const tr::TagTrackFrame& f) {
    return writer ? writer->Append(f) : Result<void>{};
  };
  if (replay) {
    // --record keeps the replayed detections: a copy of the track (cut at --frames).
    for (const tr::TagTrackFrame& f : replay->frames) {
      if ((frames > 0 && done >= frames) || StopRequested()) break;
      if (auto appended = record(f); !appended)
        return fail(kExitFailure, appended.error().message());
      emit(tracker.Update(f.stamp_ns, f.frame, f.detections, f.full_frame), std::nullopt);
    }
  } else {
    while ((frames == 0 || done < frames) && !StopRequested()) {
      auto status = source->Next(frame);
      if (!status) return fail(kExitFailure, status.error().message());
      if (*status == tr::SourceStatus::kEnd) break;
      if (*status == tr::SourceStatus::kWaiting) continue;
      const tr::TrackOutput& out = tr::TrackFrame(*detector, tracker, frame, found);
      if (auto appended = record({frame.index, frame.stamp_ns, frame.image.width,
                                  frame.image.height, out.full_frame, found});
          !appended)
        return fail(kExitFailure, appended.error().message());
      emit(out, source->truth());
    }
  }

  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const double last_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - second_start).count();
  if (second.frames > 0) fmt::print("{}\n", second.Line(std::max(last_s, 1e-9), wall_s));
  fmt::print("{} frames in {:.1f} s ({:.1f} frames/s)\n", done, wall_s,
             done / std::max(wall_s, 1e-9));
  if (!truth_err_mm.empty()) {
    std::ranges::sort(truth_err_mm);
    fmt::print(
        "can vs ground truth: {} frames measured, position error median {:.3f} mm, p95 {:.3f} mm\n",
        truth_err_mm.size(), truth_err_mm[truth_err_mm.size() / 2],
        truth_err_mm[std::min(truth_err_mm.size() - 1, truth_err_mm.size() * 95 / 100)]);
  }
  if (log) {
    if (auto committed = log->Commit(); !committed)
      return fail(kExitFailure, committed.error().message());
  }
  if (writer) {
    if (auto closed = writer->Close(); !closed) return fail(kExitFailure, closed.error().message());
    if (writer->frames() == 0) fmt::print("no frames recorded: {} not written\n", args.record);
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
                  "synthetic | v4l2:/dev/videoN | file:VIDEO_OR_IMAGE_FOLDER | track:TAG_TRACK")
      ->required();
  cmd->add_option("--config", args->config,
                  "tracking.toml (default: the data folder's tracking/tracking.toml)");
  cmd->add_option("--record", args->record,
                  "record a tag track to this new file (never overwritten); with track:X, the "
                  "replayed detections");
  cmd->add_option("--out", args->out, "write the pose log (JSON Lines) here");
  cmd->add_option("--frames", args->frames,
                  fmt::format("stop after N frames (default: the source's end; synthetic: {})",
                              kSyntheticDefaultFrames))
      ->check(CLI::NonNegativeNumber);
  cmd->callback([args, &exit_code] { exit_code = RunTrack(*args); });
}

}  // namespace kobito::runtime
