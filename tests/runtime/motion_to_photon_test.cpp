// Motion to photon in the installation's loop: with the display's latency from the blink test,
// every drawn frame's motion-to-photon latency is its frame-out latency plus that latency, and
// the run's timing line reports it; without it, it is not reported at all.
#include <gtest/gtest.h>

#include <fstream>
#include <optional>

#include "kobito/runtime/frame_loop.hpp"
#include "kobito/runtime/installation.hpp"
#include "render_scene.hpp"
#include "temp_dir.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

struct Ran {
  TimingStats timing;
  FrameTiming last;
  std::string log;
};

Ran RunThreeFrames(std::optional<double> display_latency_ms) {
  auto inst = LoadInstallation({});
  EXPECT_TRUE(inst) << inst.error().message();
  auto scene = LoadSyntheticSceneDef(inst->def.data.synthetic);
  EXPECT_TRUE(scene);
  auto camera = tr::OpenSyntheticSource(inst->tracking, *scene, inst->table_top_m(), 0);
  EXPECT_TRUE(camera);
  auto detector = tr::TagDetector::Create(inst->tracking.detector);
  EXPECT_TRUE(detector);
  tr::Tracker tracker(inst->tracking);
  auto pipeline = Pipeline::Create(inst->sim);
  EXPECT_TRUE(pipeline);
  auto window = OpenInstallationWindow(*inst, inst->tracking.camera, window::Presentation::kHidden);
  EXPECT_TRUE(window) << window.error().message();
  window::PinGlDriver();
  const auto log_file = test_support::FreshDir("m2p") / "kobito.log";
  auto log = Logger::Open({.file = log_file, .max_file_bytes = 1'000'000}, false);
  EXPECT_TRUE(log);
  WindowSink sink(*window, {.can_size_m = inst->sim.world.can_size_m});
  CameraDetections detections("synthetic camera", **camera, *detector);
  FrameLoop loop({.max_frames = 3, .timing_every_s = 0, .display_latency_ms = display_latency_ms},
                 detections, tracker, &*pipeline, *log, {.window = &sink});
  auto ran = loop.Run();
  EXPECT_TRUE(ran) << ran.error().message();
  std::ifstream in(log_file);
  return {loop.timing(),
          loop.last_timing(),
          {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()}};
}

TEST(MotionToPhoton, IsFrameOutPlusTheDisplayLatencyOfEveryDrawnFrame) {
  const Ran ran = RunThreeFrames(83.5);
  EXPECT_EQ(ran.timing.count(Stage::kFrameOut), 3);
  EXPECT_EQ(ran.timing.count(Stage::kMotionToPhoton), 3);
  EXPECT_EQ(ran.last[Stage::kMotionToPhoton] - ran.last[Stage::kFrameOut], 83'500'000);
  EXPECT_NE(ran.log.find("| motion_to_photon "), std::string::npos) << ran.log;
}

TEST(MotionToPhoton, IsNotReportedWithoutAMeasuredDisplay) {
  const Ran ran = RunThreeFrames(std::nullopt);
  EXPECT_EQ(ran.timing.count(Stage::kFrameOut), 3);
  EXPECT_EQ(ran.timing.count(Stage::kMotionToPhoton), 0);
  EXPECT_EQ(ran.last[Stage::kMotionToPhoton], FrameTiming::kNone);
  EXPECT_EQ(ran.log.find("motion_to_photon"), std::string::npos) << ran.log;
}

}  // namespace
}  // namespace kobito::runtime
