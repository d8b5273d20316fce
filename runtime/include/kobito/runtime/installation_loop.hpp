// What `kobito run` (a V4L2 camera, the USB stage) and `kobito demo` (the synthetic camera, the
// simulated stage) set up alike around their camera and prop drive: the tag detector, the
// pipeline coupled to the drive, the Kobito Window, the outputs (--record, --out) and the tracker,
// and the frame loop over them (frame_loop.hpp).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "kobito/config/durable_file.hpp"
#include "kobito/runtime/frame_loop.hpp"
#include "kobito/runtime/installation.hpp"

namespace kobito::runtime {

struct InstallationLoopOptions {
  std::string record;  // the tag track; empty: none
  std::string out;     // the state log; empty: none
  bool force = false;  // replace existing outputs (CheckOutputFiles has refused them without)
  std::optional<window::Presentation> window = std::nullopt;  // none: nothing is drawn
  PropLoop* drive = nullptr;  // the prop drive (its reach is the pipeline's coupling); null: none
};

// Why the set-up failed: a bad data file or output (nothing was run), the window (the display),
// or a signal came first (nothing written).
struct SetupFailure {
  enum Kind { kBadInput, kWindow, kStopped } kind;
  Error error;
};

class InstallationLoop {
 public:
  static std::expected<std::unique_ptr<InstallationLoop>, SetupFailure> Open(
      const Installation& inst, Logger& log, const InstallationLoopOptions& options);

  tracking::TagDetector& detector() { return *detector_; }
  Pipeline& pipeline() { return *pipeline_; }
  window::KobitoWindow* window() { return window_ ? &*window_ : nullptr; }

  // Runs the frame loop over `source` (the settings' timing and display latency are the
  // installation's), then commits the state log and closes the tag track, durably. `command`:
  // FrameSinks::command.
  Result<FrameLoopResult> Run(DetectionSource& source, FrameLoopSettings settings,
                              std::function<Result<void>(const FrameResult&)> command = {});
  const TimingStats& timing() const { return loop_->timing(); }  // after Run
  // What a full disk kept out of the outputs and the log file, for the run's summary: "120
  // frames of track.ktt, 120 frames of state.jsonl, 35 lines of kobito.log" (empty: nothing).
  std::string DiskLoss() const;

 private:
  InstallationLoop(const Installation& inst, Logger& log, PropLoop* drive)
      : inst_(&inst), log_(&log), drive_(drive) {}
  const Installation* inst_;
  Logger* log_;
  PropLoop* drive_;
  std::optional<tracking::TagDetector> detector_;
  std::optional<Pipeline> pipeline_;
  std::optional<window::KobitoWindow> window_;
  std::optional<WindowSink> window_sink_;
  std::optional<tracking::TagTrackWriter> recorder_;
  std::optional<PartialFile> state_log_;
  std::optional<tracking::Tracker> tracker_;
  std::optional<FrameLoop> loop_;
};

}  // namespace kobito::runtime
