#include "kobito/runtime/frame_loop.hpp"

#include <fmt/format.h>

#include <chrono>
#include <thread>

#include "kobito/runtime/stop_signals.hpp"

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

FrameLoop::FrameLoop(FrameLoopSettings settings, DetectionSource& source, tr::Tracker& tracker,
                     Pipeline* pipeline, Logger& log, FrameSinks sinks)
    : settings_(std::move(settings)),
      source_(&source),
      tracker_(&tracker),
      pipeline_(pipeline),
      log_(&log),
      sinks_(std::move(sinks)),
      repeated_(tracker.def()) {}

Result<FrameLoopResult> FrameLoop::Run() {
  Logger& log = *log_;
  WindowSink* window = sinks_.window;
  FrameLoopResult result;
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
    auto status = source_->Next(input_);
    if (!status) return std::unexpected(status.error());
    if (*status == tr::SourceStatus::kEnd) {
      result.end = LoopEnd::kSourceEnded;
      break;
    }
    if (*status == tr::SourceStatus::kWaiting) {
      const StampNs now = SteadyNowNs();
      if (!lost && Seconds(now - last_frame_ns) >= settings_.lost_after_s) {
        log.Warn("{}: no frames for {:.1f} s (unplugged or stalled?); retrying", source_->name(),
                 Seconds(now - last_frame_ns));
        lost = true;
      }
      if (window && window->Closed()) {
        result.end = LoopEnd::kWindowClosed;
        break;
      }
      continue;
    }

    // Frame in, at its stamp's pace when shown.
    const tr::TagTrackFrame& frame = *input_.detections;
    StampNs now = SteadyNowNs();
    if (lost) {
      log.Info("{}: frames again after {:.1f} s", source_->name(), Seconds(now - last_frame_ns));
      lost = false;
    }
    if (!first_stamp_ns) first_stamp_ns = frame.stamp_ns;
    if (settings_.real_time) {
      const StampNs due = start_ns + (frame.stamp_ns - *first_stamp_ns);
      if (due > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
      now = SteadyNowNs();
    }
    last_frame_ns = now;
    const StampNs in_ns = source_->stamps_are_exposures() ? frame.stamp_ns : now;
    timing_.Start(frame.frame, frame.stamp_ns, in_ns);

    // Detections, poses, the prop state.
    source_->Detect(*tracker_, input_);
    const tr::TrackOutput& out =
        tracker_->Update(frame.stamp_ns, frame.frame, frame.detections, frame.full_frame);
    if (input_.image) timing_[Stage::kDetect] = input_.detect_ns;
    timing_[Stage::kTrack] = SteadyNowNs() - now - input_.detect_ns;
    repeated_.Observe(frame.detections, frame.frame, log);

    // Simulation and animation up to the frame's stamp.
    if (pipeline_) {
      lines_.clear();
      pipeline_->Step(out, sinks_.state_log ? &lines_ : nullptr, &timing_);
      if (settings_.tool && pipeline_->refused().count > 0)
        return std::unexpected(*pipeline_->refused().first);
    }
    const StampNs poses_ns = SteadyNowNs();
    timing_[Stage::kPosesReady] = poses_ns - in_ns;
    if (pipeline_) resets_.Observe(*pipeline_, log, poses_ns);

    if (auto sunk = Sink({input_, out, pipeline_, timing_}, result.frames); !sunk)
      return std::unexpected(sunk.error());
    ++result.frames;
    total_.Add(timing_);
    interval_.Add(timing_);
    if (settings_.timing_every_s > 0 &&
        Seconds(SteadyNowNs() - last_timing_log_ns) >= settings_.timing_every_s) {
      log.Info("timing: {}", interval_.Line());
      interval_.Clear();
      last_timing_log_ns = SteadyNowNs();
    }
    if (window && window->Closed()) {
      result.end = LoopEnd::kWindowClosed;
      break;
    }
  }
  if (pipeline_) resets_.Flush(*pipeline_, log);
  result.wall_s = Seconds(SteadyNowNs() - start_ns);
  if (result.frames > 0) log.Info("timing of the run: {}", total_.Line());
  return result;
}

Result<void> FrameLoop::Sink(const FrameResult& result, std::int64_t n) {
  if (sinks_.window) {
    if (auto drawn = sinks_.window->Take(result, n, timing_); !drawn) return drawn;
    if (settings_.display_latency_ms && timing_[Stage::kDraw] != FrameTiming::kNone)
      timing_[Stage::kMotionToPhoton] =
          timing_[Stage::kFrameOut] + std::llround(*settings_.display_latency_ms * 1e6);
  }
  const tr::TagTrackFrame& frame = *result.input.detections;
  const StampNs log_from_ns = SteadyNowNs();
  if (tracking::TagTrackWriter* recorder = sinks_.recorder) {
    if (settings_.tool) {
      if (auto appended = recorder->Append(frame); !appended) return appended;
    } else {
      auto appended = recorder->AppendOrDrop(frame);
      if (!appended) return std::unexpected(appended.error());
      ReportDisk(*appended, recorder->records(), recorder->path(), frame.frame, track_lost_from_,
                 *log_);
    }
  }
  if (PartialFile* state_log = sinks_.state_log; state_log && !lines_.empty()) {
    if (settings_.tool) {
      state_log->stream() << lines_;  // a failed write fails the commit, naming the reason
    } else {
      auto appended = state_log->Append(lines_, frame.stamp_ns);
      if (!appended) return std::unexpected(appended.error());
      ReportDisk(*appended, state_log->records(), state_log->target(), frame.frame,
                 state_lost_from_, *log_);
    }
  }
  if (sinks_.recorder || sinks_.state_log) timing_.Add(Stage::kLog, SteadyNowNs() - log_from_ns);
  if (sinks_.drive) sinks_.drive->Command(result);
  if (sinks_.command) return sinks_.command(result);
  return {};
}

}  // namespace kobito::runtime
