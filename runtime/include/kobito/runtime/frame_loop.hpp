// The installation's one frame loop (shared/DESIGN.md, "One frame loop"), run by `kobito run`,
// `demo`, `replay` and `track`. Per frame:
//   1. the detection source yields a frame input: a camera's frame detected where the tracker
//      plans, or a recorded tag track's frame (detection_source.hpp)
//   2. the tracker turns its detections into poses and the prop state
//   3. Pipeline::Step (when the loop has a pipeline): the world ticks up to the frame's stamp,
//      every Kobito is animated
//   4. the frame result goes to the sinks in a fixed order: the Kobito Window, the tag track
//      recorder, the state log, the prop drive, then the command's own (kobito track's pose log,
//      the demo's fault injector)
// The loop fills a FrameTiming for every frame (stage times, latencies, logged every
// timing_every_s), paces a shown run to the stamps, reports a source that stops delivering
// (once, naming it) while the window stays responsive, reports the world's resets, and ends
// between frames on Ctrl-C or SIGTERM (stop_signals.hpp: the command holds the StopSignals), at
// the source's end, when the window is closed, or after max_frames / max_seconds.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "kobito/config/durable_file.hpp"
#include "kobito/runtime/detection_source.hpp"
#include "kobito/runtime/frame_timing.hpp"
#include "kobito/runtime/logger.hpp"
#include "kobito/runtime/pipeline.hpp"
#include "kobito/runtime/prop_loop.hpp"
#include "kobito/runtime/tag_reporter.hpp"
#include "kobito/runtime/window_sink.hpp"
#include "kobito/tracking/tag_track.hpp"
#include "kobito/tracking/tracker.hpp"

namespace kobito::runtime {

struct FrameLoopSettings {
  // Do not run ahead of the frames' stamps: a synthetic camera or a track shown in a window
  // plays in real time.
  bool real_time = false;
  std::int64_t max_frames = 0;  // stop after this many frames (0: no limit)
  double max_seconds = 0;       // stop after this long, wall clock (0: no limit)
  double lost_after_s = 1.0;    // no frame for this long: the source is reported lost
  double timing_every_s = 60;   // log the timing percentiles this often (0: at the end only)
  // The display's latency from the blink test (kobito calibrate display): a drawn frame's
  // motion-to-photon latency is its frame-out latency plus this. Unset: not reported.
  std::optional<double> display_latency_ms = std::nullopt;
  // A tool (replay, track) ends with the error where the installation (run, demo) reports it and
  // goes on: a state-log line the pipeline had to leave out (a NaN); a full disk, on which the
  // installation drops the tag track's and the state log's records whole, says so once per
  // outage naming the file and the frame, and goes on writing when there is space again, saying
  // how many frames were lost (kobito/config/record_file.hpp).
  bool tool = false;
};

// What the sinks get: one frame's input, the tracker's output and, with a pipeline, the world and
// the Kobitos' poses after the frame's ticks.
struct FrameResult {
  const FrameInput& input;
  const tracking::TrackOutput& track;
  const Pipeline* pipeline;  // null when the loop only tracks (kobito track)
  const FrameTiming& timing;
};

// The sinks, each optional, taken in this order.
struct FrameSinks {
  WindowSink* window = nullptr;
  tracking::TagTrackWriter* recorder = nullptr;  // every frame's detections (--record)
  PartialFile* state_log = nullptr;              // each frame's tick lines, one record (--out)
  PropLoop* drive = nullptr;                     // the coupling's target to the prop drive
  // The command's own outputs, last. An error ends the run with it.
  std::function<Result<void>(const FrameResult&)> command = {};
};

enum class LoopEnd { kFrames, kTime, kSourceEnded, kWindowClosed, kInterrupted };

struct FrameLoopResult {
  std::int64_t frames = 0;  // delivered by the source and processed
  double wall_s = 0;
  LoopEnd end = LoopEnd::kFrames;
};

class FrameLoop {
 public:
  // `pipeline` may be null (tracking only); the others are owned by the caller and outlive the
  // loop.
  FrameLoop(FrameLoopSettings settings, DetectionSource& source, tracking::Tracker& tracker,
            Pipeline* pipeline, Logger& log, FrameSinks sinks);

  // Runs to the first end. Fails when the source cannot go on or a sink cannot write (the error
  // names it); a lost camera is not an error.
  Result<FrameLoopResult> Run();

  const FrameTiming& last_timing() const { return timing_; }  // the last frame's
  const TimingStats& timing() const { return total_; }        // every frame's

 private:
  Result<void> Sink(const FrameResult& result, std::int64_t n);  // frame n of the run

  FrameLoopSettings settings_;
  DetectionSource* source_;
  tracking::Tracker* tracker_;
  Pipeline* pipeline_;
  Logger* log_;
  FrameSinks sinks_;
  FrameInput input_;
  std::string lines_;  // the frame's state-log lines
  FrameTiming timing_;
  TimingStats total_, interval_;
  ResetReporter resets_;
  RepeatedTagReporter repeated_;
  // The first frame each output (the tag track, the state log) lost in its current outage.
  std::int64_t track_lost_from_ = 0, state_lost_from_ = 0;
};

}  // namespace kobito::runtime
