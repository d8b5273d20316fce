// `kobito replay TRACK --out DIR`: a recorded tag track through poses -> sim -> animation,
// headless, writing the state log and summary.json. The state log is byte for byte what the live
// run (kobito demo --record) wrote, and two replays give identical state logs.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <vector>

#include "commands.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/runtime/pipeline.hpp"
#include "kobito/runtime/state_log.hpp"
#include "kobito/tracking/tag_track.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

struct ReplayArgs {
  std::string track;
  std::string out_dir;
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[size_t(q * double(v.size() - 1) + 0.5)];
}

std::string Summary(const Pipeline& p, const tr::TagTrack& track,
                    const std::vector<double>& frame_ms) {
  const sim::World& w = p.world();
  const double duration_s =
      track.frames.empty()
          ? 0.0
          : double(track.frames.back().stamp_ns - track.frames.front().stamp_ns) * 1e-9;
  std::string kobitos;
  for (int i = 0; i < w.kobito_count(); ++i) {
    const KobitoStats& s = p.stats().kobitos()[size_t(i)];
    kobitos += fmt::format(
        "{}\n    {{\"id\": {}, \"distance_m\": {:.4f}, \"falls\": {}, \"standups\": {}, "
        "\"pushes\": {}}}",
        i ? "," : "", i, s.distance_m, s.falls, s.standups, s.pushes);
  }
  return fmt::format(
      "{{\n  \"frames\": {},\n  \"duration_s\": {:.3f},\n  \"ticks\": {},\n  \"kobitos\": [{}\n  "
      "],\n"
      "  \"resets\": {{\"kobitos\": {}, \"cans\": {}}},\n  \"can_travel_m\": {:.4f},\n  "
      "\"max_can_reprojection_error_px\": {:.3f},\n"
      "  \"frame_ms\": {{\"p50\": {:.3f}, \"p90\": {:.3f}, \"p99\": {:.3f}}}\n}}\n",
      track.frames.size(), duration_s, w.tick(), kobitos, w.resets().kobitos, w.resets().cans,
      p.stats().can_travel_m(), p.max_can_err_px(), Percentile(frame_ms, 0.5),
      Percentile(frame_ms, 0.9), Percentile(frame_ms, 0.99));
}

int RunReplay(const ReplayArgs& args) {
  auto fail = [](int code, const std::string& what) {
    fmt::print(stderr, "kobito replay: {}\n", what);
    return code;
  };
  const std::filesystem::path data = DefaultDataDir();
  auto sim = LoadSimData(data);
  if (!sim) return fail(kExitBadInput, sim.error().message());
  auto def = tr::LoadTrackingDef(data / "tracking" / "tracking.toml", sim->world.can_size_m);
  if (!def) return fail(kExitBadInput, def.error().message());
  auto track = tr::ReadTagTrack(args.track);
  if (!track) return fail(kExitBadInput, track.error().message());
  if (track->warning) fmt::print(stderr, "kobito replay: warning: {}\n", *track->warning);
  auto recorded = tr::WithRecordedModels(*def, track->header);
  if (!recorded) return fail(kExitBadInput, recorded.error().message());
  auto pipeline = Pipeline::Create(*sim);
  if (!pipeline) return fail(kExitBadInput, pipeline.error().message());

  const std::filesystem::path dir = args.out_dir;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  const std::filesystem::path log_path = dir / "state.jsonl", partial = dir / "state.jsonl.partial";
  std::ofstream log(partial, std::ios::binary | std::ios::trunc);
  if (!log)
    return fail(kExitBadInput, fmt::format("{}: cannot write the state log", log_path.string()));
  log << StateLogHeader("demo", pipeline->world(), 0) << '\n';

  tr::Tracker tracker(*recorded);
  std::vector<double> frame_ms;
  frame_ms.reserve(track->frames.size());
  const auto start = std::chrono::steady_clock::now();
  for (const tr::TagTrackFrame& f : track->frames) {
    const auto t0 = std::chrono::steady_clock::now();
    pipeline->Step(tracker.Update(f.stamp_ns, f.frame, f.detections, f.full_frame), &log);
    frame_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  log.close();
  if (!log)
    return fail(kExitFailure, fmt::format("{}: writing the state log failed", partial.string()));
  std::filesystem::rename(partial, log_path);
  const std::filesystem::path summary = dir / "summary.json";
  std::ofstream(dir / "summary.json.partial") << Summary(*pipeline, *track, frame_ms);
  std::filesystem::rename(dir / "summary.json.partial", summary);
  fmt::print("replay: {} frames, {:.1f} s simulated in {:.2f} s ({:.0f}x real time)\n",
             track->frames.size(), pipeline->world().time_s(), wall_s,
             pipeline->world().time_s() / std::max(wall_s, 1e-9));
  fmt::print("state log: {}\nsummary: {}\n", log_path.string(), summary.string());
  return kExitOk;
}

}  // namespace

void AddReplayCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* cmd =
      app.add_subcommand("replay", "Replay a tag track headless through sim and animation");
  cmd->add_option("track", args->track, "Tag track (kobito demo --record, kobito track --record)")
      ->required();
  cmd->add_option("--out", args->out_dir, "Folder for state.jsonl and summary.json")->required();
  cmd->callback([args, &exit_code] { exit_code = RunReplay(*args); });
}

}  // namespace kobito::runtime
