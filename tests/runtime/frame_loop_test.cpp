// The installation's one frame loop on a camera that stops delivering for a while: it says so once,
// naming the camera, keeps going, says when frames are back, and every frame is tracked, simulated
// and timed.
#include "kobito/runtime/frame_loop.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "kobito/runtime/installation.hpp"
#include "temp_dir.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

// Synthetic frames with a gap: `before` frames, then `waits` calls that find no frame (2 ms
// each, like a camera's poll timing out), then `after` frames, then the end.
class GappyCamera final : public tr::FrameSource {
 public:
  GappyCamera(std::unique_ptr<tr::FrameSource> frames, int before, int waits, int after)
      : frames_(std::move(frames)), before_(before), waits_(waits), after_(after) {}
  Result<tr::SourceStatus> Next(tr::Frame& out) override {
    if (delivered_ == before_ && waits_ > 0) {
      --waits_;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      return tr::SourceStatus::kWaiting;
    }
    if (delivered_ == before_ + after_) return tr::SourceStatus::kEnd;
    ++delivered_;
    return frames_->Next(out);
  }

 private:
  std::unique_ptr<tr::FrameSource> frames_;
  int before_, waits_, after_, delivered_ = 0;
};

TEST(FrameLoop, ALostCameraIsReportedOnceAndTheLoopGoesOnWhenItIsBack) {
  auto inst = LoadInstallation({});
  ASSERT_TRUE(inst) << inst.error().message();
  auto scene = LoadSyntheticSceneDef(inst->def.data.synthetic);
  ASSERT_TRUE(scene);
  auto synthetic = tr::OpenSyntheticSource(inst->tracking, *scene, inst->table_top_m(), 0);
  ASSERT_TRUE(synthetic);
  GappyCamera camera(std::move(*synthetic), 2, 30, 2);
  auto detector = tr::TagDetector::Create(inst->tracking.detector);
  ASSERT_TRUE(detector);
  tr::Tracker tracker(inst->tracking);
  auto pipeline = Pipeline::Create(inst->sim);
  ASSERT_TRUE(pipeline);
  const auto dir = test_support::FreshDir("log");
  const auto log_file = dir / "kobito.log";
  auto log = Logger::Open({.file = log_file, .max_file_bytes = 1'000'000}, false);
  ASSERT_TRUE(log);
  auto state_log = PartialFile::Create(dir / "state.jsonl", "the state log");
  ASSERT_TRUE(state_log);
  std::vector<std::int64_t> asked;

  CameraDetections detections("/dev/video7", camera, *detector,
                              [&](std::int64_t frame) { asked.push_back(frame); });
  FrameLoop loop({.lost_after_s = 0.02, .timing_every_s = 0}, detections, tracker, &*pipeline, *log,
                 {.state_log = &*state_log});
  auto ran = loop.Run();
  ASSERT_TRUE(ran) << ran.error().message();
  EXPECT_EQ(ran->frames, 4);
  EXPECT_EQ(ran->end, LoopEnd::kSourceEnded);

  std::ifstream in(log_file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string lost = "warn  /dev/video7: no frames for";
  const auto at = text.find(lost);
  EXPECT_NE(at, std::string::npos) << text;
  EXPECT_EQ(text.find("no frames", at + lost.size()), std::string::npos) << "once:\n" << text;
  EXPECT_NE(text.find("info  /dev/video7: frames again after"), std::string::npos) << text;
  EXPECT_NE(text.find("timing of the run: detect"), std::string::npos) << text;

  // The demo world is moved before every attempt, in frame order.
  ASSERT_FALSE(asked.empty());
  EXPECT_EQ(asked.front(), 0);
  EXPECT_EQ(asked.back(), 4);
  EXPECT_TRUE(std::ranges::is_sorted(asked));
  // Every frame was timed through poses; nothing was drawn.
  for (Stage s : {Stage::kDetect, Stage::kTrack, Stage::kSim, Stage::kAnimation, Stage::kLog,
                  Stage::kPosesReady})
    EXPECT_EQ(loop.timing().count(s), 4) << StageName(s);
  EXPECT_EQ(loop.timing().count(Stage::kDraw), 0);
  EXPECT_EQ(loop.last_timing().frame, 3);
  // Ticks at 60 Hz up to the last frame's stamp, 3/30 s.
  ASSERT_TRUE(state_log->Commit());
  std::ifstream state(dir / "state.jsonl");
  const std::string lines((std::istreambuf_iterator<char>(state)),
                          std::istreambuf_iterator<char>());
  EXPECT_EQ(std::ranges::count(lines, '\n'), 7);
}

// A state-log line that cannot be written (a NaN: here a tracked can pose that is not a number,
// for two frames) is left out: the installation logs the first, naming the tick and the field,
// counts them all at the end, and goes on writing the lines after it.
TEST(FrameLoop, AStateLogLineWithANanIsLeftOutReportedOnceAndTheRunGoesOn) {
  auto inst = LoadInstallation({});
  ASSERT_TRUE(inst) << inst.error().message();
  auto pipeline = Pipeline::Create(inst->sim);
  ASSERT_TRUE(pipeline);
  const auto log_file = test_support::FreshDir("nan_log") / "kobito.log";
  auto log = Logger::Open({.file = log_file, .max_file_bytes = 1'000'000}, false);
  ASSERT_TRUE(log);
  std::string state_log;
  ResetReporter reporter;
  tr::TrackOutput out;
  out.prop.ever_seen = out.prop.tracked = true;
  out.prop.T_table_can = {{0.0, 0.04, 0.05}, {1, 0, 0, 0}};
  for (int f = 0; f < 12; ++f) {
    out.frame = f;
    out.stamp_ns = StampNs(f) * 33'333'333;
    out.prop.T_table_can.p.x = f == 3 || f == 4 ? std::nan("") : 0.0;
    pipeline->Step(out, &state_log);
    reporter.Observe(*pipeline, *log, SteadyNowNs());
  }
  reporter.Flush(*pipeline, *log);

  const std::int64_t refused = pipeline->refused().count;
  EXPECT_GT(refused, 0);
  const std::string& lines = state_log;
  EXPECT_EQ(std::ranges::count(lines, '\n') + refused, pipeline->world().tick());
  EXPECT_EQ(lines.find("nan"), std::string::npos);
  std::ifstream in(log_file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string first = pipeline->refused().first->message();
  EXPECT_TRUE(first.starts_with("the state log: tick ")) << first;
  EXPECT_TRUE(first.ends_with(": can.p[0]: not a finite number (nan)")) << first;
  const std::string once = first + ": the line is left out of the state log, the run goes on";
  const auto at = text.find(once);
  EXPECT_NE(at, std::string::npos) << text;
  EXPECT_EQ(text.find("left out of the state log, the run", at + once.size()), std::string::npos)
      << text;
  EXPECT_NE(text.find(fmt::format("{} lines were left out of the state log in all", refused)),
            std::string::npos)
      << text;
  // The lines after the gap are the can back where it was tracked.
  EXPECT_NE(lines.rfind("\"can\":{\"p\":[0.000000,"), std::string::npos);
}

}  // namespace
}  // namespace kobito::runtime
