// A recorded tag track through poses -> sim -> animation, and the Kobito Window when asked
// (`kobito replay`, the runtime benchmark). The state log is byte for byte what the live run
// wrote: drawing and timing never touch the simulation.
#pragma once

#include <filesystem>
#include <ostream>

#include "kobito/runtime/frame_timing.hpp"
#include "kobito/runtime/logger.hpp"
#include "kobito/runtime/pipeline.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tag_track.hpp"
#include "kobito/window/window.hpp"

namespace kobito::runtime {

struct ReplayOptions {
  std::ostream* state_log = nullptr;  // the state log's tick lines
  Logger* log = nullptr;              // resets after blow-ups, layout tags seen twice
  double can_edge_m = 0.08;
  // Drawing: a track holds no images, so the background is the synthetic scene rendered from the
  // tracked camera and can poses. Frames before the camera's pose is known are not drawn.
  KobitoWindow* window = nullptr;  // null: nothing drawn
  bool window_shown = false;       // plays at the recorded speed; closing the window stops
  const tracking::SceneRenderer* background = nullptr;  // needed with a window
  int frames_every = 0;                                 // > 0: every N-th frame as PNG ...
  std::filesystem::path frames_dir = {};                // ... into this folder, NNNNNN.png
};

struct ReplayResult {
  std::int64_t frames = 0;  // replayed (fewer than the track's if the window was closed or a
                            // signal asked to stop, stop_signals.hpp)
  std::int64_t pngs = 0;
  double wall_s = 0;
  TimingStats timing;  // kTrack, kSim, kAnimation, kLog, kPosesReady, and kDraw, kFrameOut
};

// Replays `track` through a Tracker of `def` (the track's recorded models) into `pipeline`.
// Fails when a PNG cannot be written.
Result<ReplayResult> ReplayTrack(const tracking::TagTrack& track, const tracking::TrackingDef& def,
                                 Pipeline& pipeline, const ReplayOptions& options);

}  // namespace kobito::runtime
