// Where a frame's time goes (issue 5, "Timing"): the time of each stage of one frame, and the
// latency from the frame coming in to its poses being ready and to its being drawn. The frame loop
// fills one FrameTiming per frame (FrameLoop::last_timing(), for the overlay) and gathers them in
// TimingStats, whose percentiles it logs; replay writes them to summary.json.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "kobito/config/types.hpp"

namespace kobito::runtime {

enum class Stage : int {
  kDetect,      // AprilTag detection (full frame or regions)
  kTrack,       // object poses, prop filter, the next frame's regions
  kSim,         // world ticks up to the frame's stamp
  kAnimation,   // keyframe animation of every Kobito after each tick
  kLog,         // state log lines and the tag track record, when written
  kDraw,        // the Kobito Window (issuing GL and, when shown, the swap)
  kPosesReady,  // latency: frame in -> every Kobito animated for it
  kFrameOut,    // latency: frame in -> drawn
  // latency: frame in -> light on the screen: frame out plus the display's latency measured by
  // the blink test (the site file's [display] latency_ms); not timed without it.
  kMotionToPhoton,
};
inline constexpr int kStageCount = 9;
// "detect", "track", "sim", "animation", "log", "draw", "poses_ready", "frame_out",
// "motion_to_photon".
std::string_view StageName(Stage stage);

// std::chrono::steady_clock now, in ns (the clock of every stamp).
StampNs SteadyNowNs();

struct FrameTiming {
  static constexpr std::int64_t kNone = -1;  // the stage did not run for this frame

  std::int64_t frame = 0;  // the frame's index from its source
  StampNs stamp_ns = 0;    // its exposure stamp
  // Frame in: the exposure stamp for a camera (steady_clock), the moment the frame was delivered
  // for a source whose stamps are not steady_clock times (the synthetic camera, a replay).
  StampNs in_ns = 0;
  std::array<std::int64_t, kStageCount> ns{};  // by Stage: time spent, or the latency; or kNone

  std::int64_t& operator[](Stage s) { return ns[size_t(s)]; }
  std::int64_t operator[](Stage s) const { return ns[size_t(s)]; }
  // A new frame: every stage kNone.
  void Start(std::int64_t frame_index, StampNs stamp, StampNs in);
  // Adds `d_ns` to a stage (kNone counts as 0).
  void Add(Stage s, std::int64_t d_ns);
};

// Percentiles of each stage over many frames. A fixed histogram with bins 4% wide from 1 us to
// 10 s, allocated once: Add does not allocate, and the percentiles are within 2% of the exact.
class TimingStats {
 public:
  TimingStats();
  void Add(const FrameTiming& t);  // stages at kNone are skipped
  void Clear();

  std::int64_t count(Stage s) const { return count_[size_t(s)]; }
  double PercentileMs(Stage s, double q) const;  // q in [0, 1]; 0 without samples
  double MeanMs(Stage s) const;
  double MaxMs(Stage s) const;

  // "detect 1.21/2.40 ms | track ... | poses_ready ... (p50/p99 over 300 frames)", the stages
  // with samples; for the log.
  std::string Line() const;

 private:
  std::vector<std::uint32_t> bins_;  // kStageCount rows of kBins
  std::array<std::int64_t, kStageCount> count_{}, sum_ns_{}, max_ns_{};
};

}  // namespace kobito::runtime
