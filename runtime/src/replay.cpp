#include "kobito/runtime/replay.hpp"

#include <fmt/format.h>

#include <chrono>
#include <thread>

#include "kobito/runtime/live_loop.hpp"
#include "kobito/runtime/stop_signals.hpp"
#include "kobito/tracking/tracker.hpp"

namespace kobito::runtime {

namespace tr = kobito::tracking;

Result<ReplayResult> ReplayTrack(const tr::TagTrack& track, const tr::TrackingDef& def,
                                 Pipeline& pipeline, const ReplayOptions& options) {
  ReplayResult result;
  tr::Tracker tracker(def);
  FrameTiming timing;
  ResetReporter resets;
  RepeatedTagReporter repeated(def);
  DrawScratch scratch;
  tr::GrayImage background;
  const StampNs start_ns = SteadyNowNs();
  for (const tr::TagTrackFrame& f : track.frames) {
    if (StopRequested()) break;
    const StampNs in_ns = SteadyNowNs();
    timing.Start(f.frame, f.stamp_ns, in_ns);
    const tr::TrackOutput& out = tracker.Update(f.stamp_ns, f.frame, f.detections, f.full_frame);
    const StampNs tracked_ns = SteadyNowNs();
    timing[Stage::kTrack] = tracked_ns - in_ns;
    pipeline.Step(out, options.state_log, &timing);
    // A replay is a tool: a state-log line it cannot write ends it.
    if (pipeline.refused().count > 0) return std::unexpected(*pipeline.refused().first);
    const StampNs poses_ns = SteadyNowNs();
    timing[Stage::kPosesReady] = poses_ns - in_ns;
    if (options.log) {
      repeated.Observe(f.detections, f.frame, *options.log);
      resets.Observe(pipeline, *options.log, poses_ns);
    }

    const bool png = options.frames_every > 0 && result.frames % options.frames_every == 0;
    if (options.window && out.camera_known && (options.window_shown || png)) {
      // The background is not the installation's work: kDraw and kFrameOut leave it out.
      background = options.background->Render({out.T_table_camera, out.prop.T_table_can},
                                              std::uint64_t(f.frame));
      const StampNs drawn_from_ns = SteadyNowNs();
      DrawTracked(*options.window, background, out, pipeline, options.can_edge_m, f.detections,
                  timing, scratch);
      const StampNs drawn_ns = SteadyNowNs();
      timing[Stage::kDraw] = drawn_ns - drawn_from_ns;
      timing[Stage::kFrameOut] = timing[Stage::kPosesReady] + timing[Stage::kDraw];
      if (png) {
        auto saved =
            options.window->SaveScreenshot(options.frames_dir / fmt::format("{:06}.png", f.frame));
        if (!saved) return std::unexpected(saved.error());
        ++result.pngs;
      }
    }
    result.timing.Add(timing);
    ++result.frames;
    if (options.window_shown) {
      const StampNs due = start_ns + (f.stamp_ns - track.frames.front().stamp_ns);
      const StampNs now = SteadyNowNs();
      if (due > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
      if (options.window->PollEvents()) break;
    }
  }
  if (options.log) resets.Flush(pipeline, *options.log);
  result.wall_s = double(SteadyNowNs() - start_ns) * 1e-9;
  return result;
}

}  // namespace kobito::runtime
