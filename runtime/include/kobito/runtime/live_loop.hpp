// The installation's main loop, one for `kobito demo` (the synthetic camera) and `kobito run` (a
// V4L2 camera), shared/DESIGN.md "One frame, end to end". Per frame:
//   1. before_frame: the demo moves its world (what the synthetic camera films)
//   2. the source delivers a frame, stamped with its exposure
//   3. TrackFrame: tag detection where the tracker plans, object poses, the prop state (a layout
//      tag seen twice in a frame is warned about, tag_reporter.hpp)
//   4. the tag track record (--record)
//   5. Pipeline::Step: the world ticks up to the frame's stamp, every Kobito is animated
//   6. after_step: the prop drive takes the coupling's target (prop_loop.hpp)
//   7. the Kobito Window draws the CG over that very frame
// filling a FrameTiming (stage times, latencies) for every frame. A camera that stops delivering
// is reported (once, naming it) and waited for while the window stays responsive; the source
// reopens it. Ctrl-C (SIGINT) or SIGTERM end the loop between frames like the end of the run
// (stop_signals.hpp: the command holds the StopSignals).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "kobito/runtime/frame_timing.hpp"
#include "kobito/runtime/logger.hpp"
#include "kobito/runtime/partial_file.hpp"
#include "kobito/runtime/pipeline.hpp"
#include "kobito/runtime/tag_reporter.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/tag_track.hpp"
#include "kobito/tracking/tracker.hpp"
#include "kobito/window/window.hpp"

namespace kobito::runtime {

struct LiveLoopSettings {
  std::string source_name;  // names the source in the log: "/dev/video0", "synthetic camera"
  // The source's stamps are steady_clock exposure times (a camera); else frame-in is the moment
  // a frame is delivered (FrameTiming::in_ns).
  bool stamps_are_exposures = false;
  // Do not run ahead of the frames' stamps: a synthetic camera shown in a window plays in real
  // time.
  bool real_time = false;
  std::int64_t max_frames = 0;  // stop after this many frames (0: no limit)
  double max_seconds = 0;       // stop after this long, wall clock (0: no limit)
  double lost_after_s = 1.0;    // no frame for this long: the source is reported lost
  double timing_every_s = 60;   // log the timing percentiles this often (0: at the end only)
  // The display's latency from the blink test (kobito calibrate display): a drawn frame's
  // motion-to-photon latency is its frame-out latency plus this. Unset: not reported.
  std::optional<double> display_latency_ms = std::nullopt;
};

// What the loop works with, owned by the caller.
struct LiveLoopParts {
  tracking::FrameSource* source = nullptr;
  tracking::TagDetector* detector = nullptr;
  tracking::Tracker* tracker = nullptr;
  Pipeline* pipeline = nullptr;
  Logger* log = nullptr;
  double can_edge_m = 0.08;
  KobitoWindow* window = nullptr;                // null: nothing is drawn
  bool window_shown = false;                     // its events are polled; closing it ends the loop
  tracking::TagTrackWriter* recorder = nullptr;  // records every frame's detections
  std::ostream* state_log = nullptr;             // the state log's tick lines
  // Called before each attempt to take frame `frame` (0, 1, ...) from the source: the demo moves
  // its world here (the synthetic can, a visitor, a dragged can) before the camera films it.
  std::function<void(std::int64_t frame)> before_frame = {};
  // Called after Pipeline::Step with the frame's tracker output: the prop drive's turn.
  std::function<void(const tracking::TrackOutput& out)> after_step = {};
};

// The loop's optional outputs, written while it runs: the tag track (--record) and the state log
// (--out), finished by the caller when the run ends.
struct LoopOutputs {
  std::optional<tracking::TagTrackWriter> recorder;
  std::optional<PartialFile> state_log;
  // Commits the state log and closes the tag track, both durably.
  Result<void> Finish();
};
// Opens the outputs asked for (an empty path: not written); the state log gets its header line.
// With `force` an existing file is replaced (the tag track at its first frame, the state log when
// committed); CheckOutputFiles has refused existing ones without it.
Result<LoopOutputs> OpenLoopOutputs(const std::string& record_file,
                                    const std::string& state_log_file,
                                    const tracking::TrackingDef& def, const sim::World& world,
                                    bool force);

// What DrawTracked fills per frame for the window and its debug overlay; sized on first use, so
// steady-state frames do not allocate.
struct DrawScratch {
  std::vector<KobitoDraw> draws;
  std::vector<TagOutline> tags;
  std::vector<KobitoLabel> labels;
  std::vector<StageTime> timing;
};

enum class LoopEnd { kFrames, kTime, kSourceEnded, kWindowClosed, kInterrupted };

struct LiveLoopResult {
  std::int64_t frames = 0;  // delivered by the source and processed
  double wall_s = 0;
  LoopEnd end = LoopEnd::kFrames;
};

class LiveLoop {
 public:
  LiveLoop(LiveLoopSettings settings, LiveLoopParts parts);

  // Runs to the first end. Fails when the source cannot go on or the recording cannot be
  // written (the error names it); a lost camera is not an error.
  Result<LiveLoopResult> Run();

  const FrameTiming& last_timing() const { return timing_; }    // the last frame's
  const TimingStats& timing() const { return total_; }          // every frame's
  const tracking::Frame& last_frame() const { return frame_; }  // the last frame taken

 private:
  LiveLoopSettings settings_;
  LiveLoopParts parts_;
  tracking::Frame frame_;
  FrameTiming timing_;
  TimingStats total_, interval_;
  ResetReporter resets_;
  RepeatedTagReporter repeated_;
  DrawScratch draw_;
};

// Draws `image` with the pipeline's Kobitos and the tracked can over it; before the camera's
// pose is known, the image alone. The overlay gets this frame's `detections`, each Kobito's
// posture, action and keyframe-space point, and `timing` (the stages measured so far).
DrawStats DrawTracked(KobitoWindow& window, const tracking::GrayImage& image,
                      const tracking::TrackOutput& out, const Pipeline& pipeline, double can_edge_m,
                      std::span<const tracking::TagDetection> detections, const FrameTiming& timing,
                      DrawScratch& scratch);

}  // namespace kobito::runtime
