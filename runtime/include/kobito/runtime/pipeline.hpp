// From the tracker's output to animated Kobitos, frame by frame (shared/DESIGN.md, "One frame,
// end to end"): the tracked can drives the kinematic can, the world ticks until it reaches the
// frame's exposure stamp, and every Kobito is animated. `kobito demo` feeds it live frames,
// `kobito replay` a recorded tag track; the same outputs give the same bytes of state log.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "kobito/runtime/frame_timing.hpp"
#include "kobito/runtime/kobito_poses.hpp"
#include "kobito/runtime/logger.hpp"
#include "kobito/runtime/sim_data.hpp"
#include "kobito/runtime/sim_stats.hpp"
#include "kobito/sim/prop_coupling.hpp"
#include "kobito/sim/scenario.hpp"
#include "kobito/tracking/tracker.hpp"

namespace kobito::runtime {

struct PipelineOptions {
  std::string_view scenario = "demo";  // its Kobitos and its kinematic can: the installation's
  // Couples the tracked can to a prop drive of this reach (docs/prop-coupling.md): every Step
  // shows the world the frame's tracked can before its ticks, and world().drive(0) is the
  // drive's target after them (prop_loop.hpp). Unset: what replay's golden expects.
  std::optional<sim::DriveReach> drive = std::nullopt;
};

class Pipeline {
 public:
  // Keeps a reference to `data`.
  static Result<Pipeline> Create(const SimData& data, const PipelineOptions& options = {});

  // Ticks the world from the last frame's time to this frame's stamp (tick_hz, counted from the
  // first frame's stamp), moving the can from its last target to the tracked pose over those
  // ticks (with the drive, the world observes the tracked can first); animates the Kobitos and
  // appends each tick's state-log line to `state_log_lines` if given (a line the state log
  // refuses, a NaN in it, is left out and counted in refused()). A gap over the world's
  // max_catch_up_s since the last frame (a camera outage, a stamp gap in a track) is not caught up
  // tick by tick: the world ticks max_catch_up_s and jumps the rest, counted in jumps().
  // With `timing`, adds the time spent to its kSim, kAnimation and (with lines) kLog.
  void Step(const tracking::TrackOutput& out, std::string* state_log_lines,
            FrameTiming* timing = nullptr);

  // Pushes Kobito `kobito` from the next tick on (a fault injected into its state, faults.hpp).
  void Push(int kobito, const sim::KobitoPush& push) { run_.mutable_world().Push(kobito, push); }

  // Frame gaps the world jumped over instead of simulating them.
  struct Jumps {
    std::int64_t count = 0;
    double skipped_s = 0.0;
  };

  // State-log lines left out because they could not be written, and why the first was.
  struct Refused {
    std::int64_t count = 0;
    std::optional<Error> first;
  };

  const sim::World& world() const { return run_.world(); }
  const Jumps& jumps() const { return jumps_; }
  const Refused& refused() const { return refused_; }
  const KobitoPoses& poses() const { return poses_; }
  const SimStats& stats() const { return stats_; }
  double max_can_err_px() const { return max_can_err_px_; }

 private:
  Pipeline(const SimData& data, sim::ScenarioRun run, bool drive);
  const SimData* data_;
  sim::ScenarioRun run_;
  KobitoPoses poses_;
  SimStats stats_;
  Pose can_target_;
  std::optional<StampNs> first_stamp_ns_;
  std::int64_t skipped_ticks_ = 0;  // of the jumps, behind the frames' stamps
  Jumps jumps_;
  Refused refused_;
  double max_can_err_px_ = 0.0;
  bool drive_ = false;  // PipelineOptions::drive
};

// Logs the world's resets after numerical blow-ups (shared/DESIGN.md, "Errors") at most once a
// second: resets since the last line are gathered and reported together. The pipeline's first
// jump over a frame gap and its first state-log line left out are logged when they happen, the
// count of all of them at the end.
class ResetReporter {
 public:
  // After a Step: counts new resets and logs them if the last line is a second old.
  void Observe(const Pipeline& pipeline, Logger& log, StampNs now_ns);
  // Logs resets not yet reported and the jumps (at the end of a run).
  void Flush(const Pipeline& pipeline, Logger& log);

 private:
  void FlushResets(const sim::World& world, Logger& log);
  sim::ResetCounts reported_;
  Throttle throttle_;
  bool jump_reported_ = false;
  bool refused_reported_ = false;
};

}  // namespace kobito::runtime
