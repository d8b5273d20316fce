// The installation's frame on the demo's synthetic camera at 1280x720 (issue 5, "Acceptance"):
// per-stage times (median, p99) through the live loop, the latency from frame in to poses ready
// (detection, poses, sim, animation; goal <= 10 ms median) and, with a display, to the drawn
// frame (Mesa's llvmpipe is not a GPU: drawing is reported apart); then the headless replay of
// the same frames' tag track, written state log included, as a multiple of real time (goal
// >= 100x). The synthetic frames are rendered before timing starts: rendering the scene is not
// the installation's work.
//   build/release/tests/bench/runtime_bench
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <optional>
#include <type_traits>

#include "kobito/config/durable_file.hpp"
#include "kobito/runtime/frame_loop.hpp"
#include "kobito/runtime/installation.hpp"
#include "kobito/runtime/state_log.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

constexpr int kFrames = 300;  // 10 s of the demo

template <class T>
T Must(Result<T> r) {
  if (!r) {
    std::fprintf(stderr, "runtime_bench: %s\n", r.error().message().c_str());
    std::exit(1);
  }
  if constexpr (!std::is_void_v<T>) return std::move(*r);
}

struct Demo {
  Installation inst;
  std::vector<tr::Frame> frames;
  tr::TagTrack track;  // the frames' detections, recorded from a live run
};

std::filesystem::path TempFile(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("kobito_runtime_bench_" + std::to_string(::getpid()) + "_" + name);
}

// The pre-rendered frames, delivered as a camera would.
class Frames final : public tr::FrameSource {
 public:
  explicit Frames(const std::vector<tr::Frame>& frames) : frames_(frames) {}
  Result<tr::SourceStatus> Next(tr::Frame& out) override {
    if (next_ == frames_.size()) return tr::SourceStatus::kEnd;
    const tr::Frame& f = frames_[next_++];
    out.image.width = f.image.width;
    out.image.height = f.image.height;
    out.image.pixels.assign(f.image.pixels.begin(), f.image.pixels.end());
    out.stamp_ns = f.stamp_ns;
    out.index = f.index;
    return tr::SourceStatus::kFrame;
  }

 private:
  const std::vector<tr::Frame>& frames_;
  size_t next_ = 0;
};

// One run of the live loop over `frames`, drawn by `window` if given.
TimingStats LiveRun(const Installation& inst, const std::vector<tr::Frame>& frames,
                    window::KobitoWindow* window, tr::TagTrackWriter* recorder) {
  Frames source(frames);
  auto detector = Must(tr::TagDetector::Create(inst.tracking.detector));
  tr::Tracker tracker(inst.tracking);
  auto pipeline = Must(Pipeline::Create(inst.sim));
  Logger quiet(LogLevel::kError);
  std::optional<WindowSink> sink;
  if (window) sink.emplace(*window, WindowSinkOptions{.can_size_m = inst.sim.world.can_size_m});
  CameraDetections camera("synthetic camera", source, detector);
  FrameLoop loop({.timing_every_s = 0}, camera, tracker, &pipeline, quiet,
                 {.window = sink ? &*sink : nullptr, .recorder = recorder});
  Must(loop.Run());
  return loop.timing();
}

const Demo& Data() {
  static const Demo d = [] {
    Demo demo{Must(LoadInstallation({})), {}, {}};
    auto scene = Must(LoadSyntheticSceneDef(demo.inst.def.data.synthetic));
    auto source =
        Must(tr::OpenSyntheticSource(demo.inst.tracking, scene, demo.inst.table_top_m(), 0));
    demo.frames.resize(kFrames);
    for (tr::Frame& f : demo.frames) Must(source->Next(f));
    const auto track_file = TempFile("demo.ktt");
    {
      auto recorder =
          Must(tr::TagTrackWriter::Create(track_file, tr::HeaderFor(demo.inst.tracking)));
      LiveRun(demo.inst, demo.frames, nullptr, &recorder);
    }
    demo.track = Must(tr::ReadTagTrack(track_file));
    std::filesystem::remove(track_file);
    return demo;
  }();
  return d;
}

std::optional<TimingStats> g_live, g_drawn, g_replay;
double g_replay_x = 0, g_replay_cpu_x = 0;

// This thread's CPU time: on a shared machine the replay's speed per CPU second is the steadier
// figure, next to the wall-clock one.
double ThreadCpuS() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
}

void BM_LiveFrames(benchmark::State& state) {
  const Demo& d = Data();
  for (auto _ : state) g_live = LiveRun(d.inst, d.frames, nullptr, nullptr);
  state.SetItemsProcessed(state.iterations() * kFrames);
}
BENCHMARK(BM_LiveFrames)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_LiveFramesDrawn(benchmark::State& state) {
  const Demo& d = Data();
  const auto settings = Must(window::LoadWindowSettings(d.inst.def.data.window));
  auto window =
      window::KobitoWindow::Create(settings, d.inst.tracking.camera, d.inst.sim.animation.model,
                                   d.inst.table_top_m(), window::Presentation::kHidden);
  if (!window) {
    state.SkipWithError(("no Kobito Window: " + window.error().message()).c_str());
    return;
  }
  for (auto _ : state) g_drawn = LiveRun(d.inst, d.frames, &*window, nullptr);
  state.SetItemsProcessed(state.iterations() * kFrames);
}
BENCHMARK(BM_LiveFramesDrawn)->Unit(benchmark::kMillisecond)->Iterations(1);

// As `kobito replay --headless` does it: tracker, sim, animation, the state log to a file.
void BM_Replay(benchmark::State& state) {
  const Demo& d = Data();
  const auto def = Must(tr::WithRecordedModels(d.inst.tracking, d.track.header));
  double sim_s = 0, wall_s = 0;
  const double cpu_start_s = ThreadCpuS();
  for (auto _ : state) {
    auto pipeline = Must(Pipeline::Create(d.inst.sim));
    auto log = Must(PartialFile::Create(TempFile("state.jsonl"), "the state log"));
    log.stream() << Must(StateLogHeader("demo", pipeline.world(), 0)) << '\n';
    TrackDetections source("demo.ktt", d.track);
    tr::Tracker tracker(def);
    Logger quiet(LogLevel::kError);
    FrameLoop loop({.timing_every_s = 0, .tool = true}, source, tracker, &pipeline, quiet,
                   {.state_log = &log});
    const FrameLoopResult replayed = Must(loop.Run());
    Must(log.Commit());
    sim_s += pipeline.world().time_s();
    wall_s += replayed.wall_s;
    g_replay = loop.timing();
  }
  std::filesystem::remove(TempFile("state.jsonl"));
  g_replay_x = sim_s / wall_s;
  g_replay_cpu_x = sim_s / (ThreadCpuS() - cpu_start_s);
  state.counters["x_real_time"] = g_replay_x;
  state.SetItemsProcessed(state.iterations() * std::int64_t(d.track.frames.size()));
}
BENCHMARK(BM_Replay)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void PrintStages(const char* title, const TimingStats& t) {
  std::printf("%s\n  %-12s %8s %8s\n", title, "stage", "p50 ms", "p99 ms");
  for (int s = 0; s < kStageCount; ++s) {
    const auto stage = Stage(s);
    if (t.count(stage) == 0) continue;
    std::printf("  %-12s %8.3f %8.3f\n", std::string(StageName(stage)).c_str(),
                t.PercentileMs(stage, 0.5), t.PercentileMs(stage, 0.99));
  }
}

}  // namespace
}  // namespace kobito::runtime

int main(int argc, char** argv) {
  using namespace kobito::runtime;
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  if (g_live) {
    PrintStages("live loop, synthetic camera 1280x720, headless:", *g_live);
    std::printf("frame in -> poses ready: median %.2f ms, p99 %.2f ms (goal: median <= 10 ms)\n",
                g_live->PercentileMs(Stage::kPosesReady, 0.5),
                g_live->PercentileMs(Stage::kPosesReady, 0.99));
  }
  if (g_drawn) {
    PrintStages("live loop with the Kobito Window (hidden; this machine's GL):", *g_drawn);
    std::printf("frame in -> frame out: median %.2f ms, p99 %.2f ms\n",
                g_drawn->PercentileMs(Stage::kFrameOut, 0.5),
                g_drawn->PercentileMs(Stage::kFrameOut, 0.99));
  }
  if (g_replay) {
    PrintStages("headless replay of the same frames' tag track:", *g_replay);
    std::printf("replay: %.0fx real time (goal: >= 100x); %.0fx per second of CPU time\n",
                g_replay_x, g_replay_cpu_x);
  }
  benchmark::Shutdown();
  return 0;
}
