#include "kobito/runtime/live_loop.hpp"

#include <fmt/format.h>

#include <chrono>
#include <thread>

#include "kobito/runtime/state_log.hpp"
#include "kobito/runtime/stop_signals.hpp"
#include "kobito/tracking/projection.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

double Seconds(StampNs ns) { return double(ns) * 1e-9; }

// A loop output's full disk, said once when its outage starts and once when it ends;
// `lost_from` keeps the outage's first frame.
void ReportDisk(Appended appended, const RecordFile& records, const std::filesystem::path& file,
                std::int64_t frame, std::int64_t& lost_from, Logger& log) {
  if (appended == Appended::kFull) {
    lost_from = frame;
    log.Error("disk full: {}: records from frame {} are not written; retrying", file.string(),
              frame);
  } else if (appended == Appended::kResumed) {
    log.Info("disk space again: {}: written again from frame {} on; {} frames were lost ({} to {})",
             file.string(), frame, records.dropped(), lost_from, frame - 1);
  }
}

}  // namespace

Result<LoopOutputs> OpenLoopOutputs(const std::string& record_file,
                                    const std::string& state_log_file, const tr::TrackingDef& def,
                                    const sim::World& world, bool force) {
  LoopOutputs outputs;
  if (!record_file.empty()) {
    auto created = tr::TagTrackWriter::Create(record_file, tr::HeaderFor(def), force);
    if (!created) return std::unexpected(created.error());
    outputs.recorder = std::move(*created);
  }
  if (!state_log_file.empty()) {
    auto created = PartialFile::Create(state_log_file, "the state log");
    if (!created) return std::unexpected(created.error());
    auto header = StateLogHeader("demo", world, 0);
    if (!header) return std::unexpected(header.error());
    outputs.state_log.emplace(std::move(*created));
    outputs.state_log->stream() << *header << '\n';
    // On the disk before the run starts: a disk already full is refused here.
    if (auto flushed = outputs.state_log->Flush(); !flushed)
      return std::unexpected(flushed.error());
  }
  return outputs;
}

std::string LoopOutputs::DiskLoss(const Logger& log) const {
  std::string text;
  auto add = [&text](std::int64_t lost, std::string_view what, const std::filesystem::path& file,
                     bool full) {
    if (lost > 0)
      text += fmt::format("{}{} {} of {}{}", text.empty() ? "" : ", ", lost, what,
                          file.filename().string(), full ? " (still full at the end)" : "");
  };
  if (recorder)
    add(recorder->records().dropped_total(), "frames", recorder->path(),
        recorder->records().full());
  if (state_log)
    add(state_log->records().dropped_total(), "frames", state_log->target(),
        state_log->records().full());
  add(log.lost_lines(), "lines", log.file(), false);
  return text;
}

Result<void> LoopOutputs::Finish() {
  Result<void> done = state_log ? state_log->Commit() : Result<void>{};
  if (recorder)
    if (auto closed = recorder->Close(); !closed && done) done = closed;
  return done;
}

DrawStats DrawTracked(KobitoWindow& window, const tr::GrayImage& image, const tr::TrackOutput& out,
                      const Pipeline& pipeline, double can_edge_m,
                      std::span<const tr::TagDetection> detections, const FrameTiming& timing,
                      DrawScratch& scratch) {
  const sim::World& world = pipeline.world();
  const auto n = size_t(world.kobito_count());
  scratch.draws.resize(n);
  scratch.labels.resize(n);
  for (int k = 0; k < world.kobito_count(); ++k) {
    const sim::KobitoView& kobito = world.kobito(k);
    const animation::Animator& animator = pipeline.poses().animator(k);
    scratch.draws[size_t(k)] = {kobito.T_table_body, &pipeline.poses().pose(k), k};
    scratch.labels[size_t(k)] = {sim::Name(kobito.ai.posture), sim::Name(kobito.ai.action),
                                 animator.set_name(), animator.k()};
  }
  scratch.tags.clear();
  for (const tr::TagDetection& d : detections) scratch.tags.push_back({d.id, d.corners_px});
  scratch.timing.clear();
  for (int s = 0; s < kStageCount; ++s)
    if (timing.ns[size_t(s)] != FrameTiming::kNone)
      scratch.timing.push_back({StageName(Stage(s)), double(timing.ns[size_t(s)]) * 1e-6});
  const bool known = out.camera_known;
  const auto kobitos =
      known ? std::span<const KobitoDraw>(scratch.draws) : std::span<const KobitoDraw>();
  return window.Draw(
      {.frame = View(image),
       .T_camera_table = known ? tr::Inverse(out.T_table_camera) : Pose{},
       .T_table_can = out.prop.T_table_can,
       .can_edge_m = can_edge_m,
       .can_present = known && out.prop.tracked,
       .kobitos = kobitos,
       .overlay = {.tags = scratch.tags, .labels = scratch.labels, .timing = scratch.timing}});
}

LiveLoop::LiveLoop(LiveLoopSettings settings, LiveLoopParts parts)
    : settings_(std::move(settings)), parts_(std::move(parts)), repeated_(parts_.tracker->def()) {}

Result<LiveLoopResult> LiveLoop::Run() {
  Logger& log = *parts_.log;
  tr::Frame& frame = frame_;
  std::vector<tr::TagDetection> found;
  LiveLoopResult result;
  const StampNs start_ns = SteadyNowNs();
  StampNs last_frame_ns = start_ns, last_timing_log_ns = start_ns;
  std::optional<StampNs> first_stamp_ns;
  bool lost = false;

  auto ended = [&](StampNs now) -> std::optional<LoopEnd> {
    if (StopRequested()) return LoopEnd::kInterrupted;
    if (settings_.max_frames > 0 && result.frames >= settings_.max_frames) return LoopEnd::kFrames;
    if (settings_.max_seconds > 0 && Seconds(now - start_ns) >= settings_.max_seconds)
      return LoopEnd::kTime;
    return std::nullopt;
  };

  for (;;) {
    if (auto end = ended(SteadyNowNs())) {
      result.end = *end;
      break;
    }
    if (parts_.before_frame) parts_.before_frame(result.frames);
    auto status = parts_.source->Next(frame);
    if (!status) return std::unexpected(status.error());
    if (*status == tr::SourceStatus::kEnd) {
      result.end = LoopEnd::kSourceEnded;
      break;
    }
    if (*status == tr::SourceStatus::kWaiting) {
      const StampNs now = SteadyNowNs();
      if (!lost && Seconds(now - last_frame_ns) >= settings_.lost_after_s) {
        log.Warn("{}: no frames for {:.1f} s (unplugged or stalled?); retrying",
                 settings_.source_name, Seconds(now - last_frame_ns));
        lost = true;
      }
      if (parts_.window_shown && parts_.window->PollEvents()) {
        result.end = LoopEnd::kWindowClosed;
        break;
      }
      continue;
    }

    // Frame in.
    StampNs now = SteadyNowNs();
    if (lost) {
      log.Info("{}: frames again after {:.1f} s", settings_.source_name,
               Seconds(now - last_frame_ns));
      lost = false;
    }
    if (!first_stamp_ns) first_stamp_ns = frame.stamp_ns;
    if (settings_.real_time) {
      const StampNs due = start_ns + (frame.stamp_ns - *first_stamp_ns);
      if (due > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
      now = SteadyNowNs();
    }
    last_frame_ns = now;
    ++result.frames;
    const StampNs in_ns = settings_.stamps_are_exposures ? frame.stamp_ns : now;
    timing_.Start(frame.index, frame.stamp_ns, in_ns);

    // Detection and poses.
    std::int64_t detect_ns = 0;
    const tr::TrackOutput& out =
        tr::TrackFrame(*parts_.detector, *parts_.tracker, frame, found, &detect_ns);
    const StampNs tracked_ns = SteadyNowNs();
    timing_[Stage::kDetect] = detect_ns;
    timing_[Stage::kTrack] = tracked_ns - now - detect_ns;
    repeated_.Observe(found, frame.index, log);
    if (parts_.recorder) {
      auto appended = parts_.recorder->AppendOrDrop({.frame = frame.index,
                                                     .stamp_ns = frame.stamp_ns,
                                                     .width_px = frame.image.width,
                                                     .height_px = frame.image.height,
                                                     .full_frame = out.full_frame,
                                                     .detections = found});
      if (!appended) return std::unexpected(appended.error());
      ReportDisk(*appended, parts_.recorder->records(), parts_.recorder->path(), frame.index,
                 track_lost_from_, log);
      timing_.Add(Stage::kLog, SteadyNowNs() - tracked_ns);
    }

    // Simulation and animation up to the frame's stamp; its ticks' lines are one record.
    parts_.pipeline->Step(out, parts_.state_log ? &ticks_ : nullptr, &timing_);
    if (parts_.state_log && !ticks_.view().empty()) {
      const StampNs logging_ns = SteadyNowNs();
      auto appended = parts_.state_log->Append(ticks_.view(), frame.stamp_ns);
      ticks_.str({});
      if (!appended) return std::unexpected(appended.error());
      ReportDisk(*appended, parts_.state_log->records(), parts_.state_log->target(), frame.index,
                 state_lost_from_, log);
      timing_.Add(Stage::kLog, SteadyNowNs() - logging_ns);
    }
    if (parts_.after_step) parts_.after_step(out);
    const StampNs poses_ns = SteadyNowNs();
    timing_[Stage::kPosesReady] = poses_ns - in_ns;
    resets_.Observe(*parts_.pipeline, log, poses_ns);

    // The CG over the very frame its poses came from.
    if (parts_.window) {
      DrawTracked(*parts_.window, frame.image, out, *parts_.pipeline, parts_.can_edge_m, found,
                  timing_, draw_);
      const StampNs drawn_ns = SteadyNowNs();
      timing_[Stage::kDraw] = drawn_ns - poses_ns;
      timing_[Stage::kFrameOut] = drawn_ns - in_ns;
      if (settings_.display_latency_ms)
        timing_[Stage::kMotionToPhoton] =
            drawn_ns - in_ns + std::llround(*settings_.display_latency_ms * 1e6);
    }
    total_.Add(timing_);
    interval_.Add(timing_);
    if (settings_.timing_every_s > 0 &&
        Seconds(SteadyNowNs() - last_timing_log_ns) >= settings_.timing_every_s) {
      log.Info("timing: {}", interval_.Line());
      interval_.Clear();
      last_timing_log_ns = SteadyNowNs();
    }
    if (parts_.window_shown && parts_.window->PollEvents()) {
      result.end = LoopEnd::kWindowClosed;
      break;
    }
  }
  resets_.Flush(*parts_.pipeline, log);
  result.wall_s = Seconds(SteadyNowNs() - start_ns);
  if (result.frames > 0) log.Info("timing of the run: {}", total_.Line());
  return result;
}

}  // namespace kobito::runtime
