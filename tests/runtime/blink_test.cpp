// The blink test's acceptance (issue 7): on a synthetic delayed loop, a camera that returns the
// window's own screen N frames late, the measured latency is exactly N frames; a camera that
// never sees the screen gets the message that says where to point it.
#include "kobito/runtime/device_calibration/blink_test.hpp"

#include <gtest/gtest.h>

#include <deque>

#include "kobito/config/data_dir.hpp"
#include "render_scene.hpp"

namespace kobito::runtime {
namespace {

constexpr StampNs kFrameNs = 40'000'000;  // a 25 fps camera

// Each Next() reads back what the window's screen shows now and returns what it showed `delay`
// frames ago, stamped with the clock, which then moves on by a frame.
class DelayedLoop final : public tracking::FrameSource {
 public:
  DelayedLoop(window::KobitoWindow& window, int delay, StampNs& clock)
      : window_(window), delay_(delay), clock_(clock) {}
  Result<tracking::SourceStatus> Next(tracking::Frame& out) override {
    window_.ReadBackScreen(screen_);
    tracking::GrayImage grey{screen_.width_px, screen_.height_px, {}};
    for (size_t i = 0; i < screen_.bgr.size(); i += 3) grey.pixels.push_back(screen_.bgr[i + 1]);
    shown_.push_back(std::move(grey));
    while (shown_.size() > size_t(delay_) + 1) shown_.pop_front();
    out.image = shown_.front();
    out.stamp_ns = clock_;
    out.index = index_++;
    clock_ += kFrameNs;
    return tracking::SourceStatus::kFrame;
  }

 private:
  window::KobitoWindow& window_;
  int delay_;
  StampNs& clock_;
  window::ColorImage screen_;
  std::deque<tracking::GrayImage> shown_;
  std::int64_t index_ = 0;
};

// A camera looking elsewhere: the same grey frame, whatever the screen shows.
class LooksAway final : public tracking::FrameSource {
 public:
  LooksAway(glm::ivec2 size, StampNs& clock) : clock_(clock) {
    frame_ = {size.x, size.y, std::vector<std::uint8_t>(size_t(size.x) * size.y, 90)};
  }
  Result<tracking::SourceStatus> Next(tracking::Frame& out) override {
    out.image = frame_;
    out.stamp_ns = clock_;
    clock_ += kFrameNs;
    return tracking::SourceStatus::kFrame;
  }

 private:
  StampNs& clock_;
  tracking::GrayImage frame_;
};

// A small camera (and screen of its size) keeps the read-backs quick.
CameraModel SmallCamera() {
  CameraModel c = window::D().tracking.camera;
  const double s = 320.0 / c.width_px;
  c.width_px = 320, c.height_px = 180;
  c.fx_px *= s, c.fy_px *= s, c.cx_px *= s, c.cy_px *= s;
  return c;
}

// The blink test as config/default/calibration/display_calibration.toml sets it.
BlinkTestDef DefaultBlinkTest() {
  auto def = LoadBlinkTestDef(DefaultDisplayCalibrationFile());
  EXPECT_TRUE(def) << def.error().message();
  return def.value_or(BlinkTestDef{});
}

window::KobitoWindow SmallWindow() {
  window::WindowSettings settings = window::D().settings;
  settings.size_px = {320, 180};
  auto w = window::KobitoWindow::Create(settings, SmallCamera(), window::D().model,
                                        window::D().table_m, window::Presentation::kHidden);
  EXPECT_TRUE(w) << w.error().message();
  window::PinGlDriver();
  return std::move(*w);
}

TEST(BlinkTest, ADelayedLoopMeasuresItsDelayInFrames) {
  window::KobitoWindow window = SmallWindow();
  for (int delay : {0, 1, 3, 5}) {
    SCOPED_TRACE(delay);
    StampNs clock = 1'000'000'000;
    DelayedLoop camera(window, delay, clock);
    BlinkTestDef def = DefaultBlinkTest();
    def.blinks = 8;
    auto r = MeasureBlinkLatency(
        window, {320, 180}, camera, [&] { return clock; }, def, "the whole screen");
    ASSERT_TRUE(r) << r.error().message();
    ASSERT_EQ(r->latency_ms.size(), 8u);
    for (double ms : r->latency_ms) EXPECT_DOUBLE_EQ(ms, delay * 40.0);
    EXPECT_DOUBLE_EQ(r->frame_ms, 40.0);
    EXPECT_DOUBLE_EQ(r->median_frames, delay);
    EXPECT_DOUBLE_EQ(r->p90_frames, delay);
    EXPECT_EQ(r->screen_cells, r->cells);  // the loop sees nothing but the screen
    std::printf("delay %d frames: median %.1f ms = %.2f frames, p90 %.1f ms = %.2f frames\n", delay,
                r->median_ms, r->median_frames, r->p90_ms, r->p90_frames);
  }
}

TEST(BlinkTest, ACameraThatNeverSeesTheScreenIsToldWhereToLook) {
  window::KobitoWindow window = SmallWindow();
  StampNs clock = 0;
  LooksAway camera({320, 180}, clock);
  auto r = MeasureBlinkLatency(
      window, {320, 180}, camera, [&] { return clock; }, DefaultBlinkTest(), "monitor 0");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("the camera never saw the blink patch at monitor 0: point "
                                     "the camera at the screen"),
            std::string::npos)
      << r.error().message();
  EXPECT_NE(r.error().message().find("0 of 240 camera image cells"), std::string::npos)
      << r.error().message();
  // display_calibration.toml's cell_px sets the cells the image is judged in: 32 px, a quarter.
  BlinkTestDef coarse = DefaultBlinkTest();
  coarse.cell_px = 32;
  r = MeasureBlinkLatency(
      window, {320, 180}, camera, [&] { return clock; }, coarse, "monitor 0");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("0 of 60 camera image cells"), std::string::npos)
      << r.error().message();
}

}  // namespace
}  // namespace kobito::runtime
