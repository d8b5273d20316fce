// Full-frame AprilTag detection (every AprilTag user's starting point: detect in the whole frame,
// then solve the pose) against the tracking pipeline (ROI detection planned from the last poses,
// full frame every roi.full_frame_interval frames or on loss) on the same rendered 1280x720
// frames, one core, one run. Prints both rates, their ratio and both pose accuracies.
//   build/rel/tests/tracking/tracking_bench
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/tracking/projection.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "kobito/tracking/tracker.hpp"

namespace kt = kobito::tracking;

namespace {

constexpr int kFrames = 150;  // 5 s of the scripted scene

struct Scene {
  kt::TrackingConfig def;
  std::vector<kt::Frame> frames;
  std::vector<kt::SceneTruth> truth;
};

const Scene& Frames() {
  static const Scene s = [] {
    const auto dir = kobito::DefaultDataDir();
    const auto world = *kobito::LoadWorldDef(dir / "world.toml");
    Scene scene_frames{
        *kt::LoadTrackingConfig(dir / "tracking/tracking.toml", world.can_size_m), {}, {}};
    const auto scene = *kobito::LoadSyntheticSceneDef(dir / "tracking/synthetic.toml");
    auto renderer = *kt::SceneRenderer::Create(scene_frames.def, scene.look,
                                               {world.table_size_m.x, world.table_size_m.z});
    for (int i = 0; i < kFrames; ++i) {
      scene_frames.truth.push_back(kt::ScriptedTruth(scene.motion, scene_frames.def.can_size_m, i));
      scene_frames.frames.push_back({renderer.Render(scene_frames.truth.back(), std::uint64_t(i)),
                                     kobito::StampNs(i) * 33'333'333, i});
    }
    return scene_frames;
  }();
  return s;
}

std::map<std::string, double> g_fps;
std::map<std::string, std::vector<double>> g_err_mm;

void Run(benchmark::State& state, bool roi) {
  const Scene& s = Frames();
  kt::TrackingConfig def = s.def;
  def.roi.enabled = roi;
  auto detector = *kt::TagDetector::Create(def.detector);
  std::vector<kt::TagDetection> found;
  std::vector<double> err_mm;
  for (auto _ : state) {
    kt::Tracker tracker(def);
    err_mm.clear();
    for (int i = 0; i < kFrames; ++i) {
      const kt::TrackOutput& out = kt::TrackFrame(detector, tracker, s.frames[i], found);
      if (out.T_table_can_measured)
        err_mm.push_back(1000 *
                         glm::length(out.T_table_can_measured->p - s.truth[i].T_table_can.p));
    }
  }
  state.SetItemsProcessed(state.iterations() * kFrames);
  g_err_mm[roi ? "tracking" : "full_frame"] = err_mm;
}

void BM_FullFrame(benchmark::State& state) { Run(state, false); }
void BM_Tracking(benchmark::State& state) { Run(state, true); }
BENCHMARK(BM_FullFrame)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_Tracking)->Unit(benchmark::kMillisecond)->MinTime(3.0);

// Captures each benchmark's time per iteration (= kFrames frames).
class Reporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      const double s_per_iter = r.GetAdjustedRealTime() / 1e3;  // unit: ms
      g_fps[r.benchmark_name().find("Tracking") != std::string::npos ? "tracking" : "full_frame"] =
          kFrames / s_per_iter;
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::ranges::sort(v);
  return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  Reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double full = g_fps["full_frame"], track = g_fps["tracking"];
  for (const char* mode : {"full_frame", "tracking"}) {
    const auto& e = g_err_mm[mode];
    std::printf(
        "%-10s %7.1f frames/s, can seen in %zu/%d frames, position error median %.3f mm, p95 %.3f "
        "mm\n",
        mode, g_fps[mode], e.size(), kFrames, Quantile(e, 0.5), Quantile(e, 0.95));
  }
  std::printf("tracking / full_frame: %.2fx (goal: >= 4x, and > 60 frames/s)\n", track / full);
  benchmark::Shutdown();
  return 0;
}
