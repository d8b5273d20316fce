// The V4L2 source's logic against a scripted fake camera behind the V4l2Device seam: format
// fallback, newest frame wins with every buffer requeued, timeouts, unplug and return, the camera's
// identity.
#include "kobito/tracking/v4l2_source.hpp"

#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <opencv2/imgcodecs.hpp>

#include "fake_v4l2.hpp"

namespace kobito::tracking {
namespace {

using namespace test_support;

Result<std::unique_ptr<FrameSource>> Open(FakeCamera& cam, const V4l2Settings& s = {}) {
  return OpenV4l2Source("/dev/video-fake", SmallCamera(), s, std::make_unique<FakeDevice>(cam));
}

TEST(V4l2Source, FallsBackToMjpegAndDecodesIt) {
  FakeCamera cam;
  cam.formats = {V4L2_PIX_FMT_MJPEG};
  auto source = Open(cam);
  ASSERT_TRUE(source) << source.error().message();
  EXPECT_EQ(cam.format, V4L2_PIX_FMT_MJPEG);
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", cv::Mat(kH, kW, CV_8UC1, cv::Scalar(77)), jpeg);
  ASSERT_TRUE(cam.Produce(0, jpeg));
  Frame f;
  ASSERT_EQ(*(*source)->Next(f), SourceStatus::kFrame);
  ASSERT_EQ(f.image.width, kW);
  EXPECT_NEAR(f.image.at(10, 10), 77, 2);
}

TEST(V4l2Source, AsksForTheFrameRateOnlyWhenGiven) {
  FakeCamera cam;
  ASSERT_TRUE(Open(cam));
  EXPECT_FALSE(cam.time_per_frame);  // the camera's own rate
  FakeCamera asked;
  ASSERT_TRUE(Open(asked, {.fps = 25.0}));
  ASSERT_TRUE(asked.time_per_frame);
  EXPECT_EQ(asked.time_per_frame->numerator, 1000u);
  EXPECT_EQ(asked.time_per_frame->denominator, 25000u);
}

TEST(V4l2Source, NoUsableFormatIsAClearError) {
  FakeCamera cam;
  cam.formats = {V4L2_PIX_FMT_RGB24};
  auto source = Open(cam);
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().message(),
            "/dev/video-fake: the camera offers neither YUYV nor MJPEG at 64x48");
  EXPECT_EQ(cam.closes, 1);
}

TEST(V4l2Source, NewestFrameWinsAndEveryBufferGoesBack) {
  FakeCamera cam;
  auto source = Open(cam);
  ASSERT_TRUE(source);
  EXPECT_EQ(cam.Queued(), 4u);
  for (int v : {10, 20, 30}) ASSERT_TRUE(cam.Produce(std::uint8_t(v)));
  Frame f;
  ASSERT_EQ(*(*source)->Next(f), SourceStatus::kFrame);
  EXPECT_EQ(f.image.at(5, 5), 30);
  // The driver's buffer time (the exposure, on the monotonic clock) is the frame's stamp, and the
  // frame loop takes it as the moment the frame came in (motion-to-photon counts from there).
  EXPECT_EQ(f.stamp_ns, cam.now / 1000 * 1000);
  EXPECT_TRUE((*source)->stamps_are_exposures());
  EXPECT_EQ(cam.Queued(), 4u);
  ASSERT_TRUE(cam.Produce(40));
  ASSERT_EQ(*(*source)->Next(f), SourceStatus::kFrame);
  EXPECT_EQ(f.image.at(5, 5), 40);
  EXPECT_EQ(f.index, 1);
  EXPECT_EQ(cam.Queued(), 4u);
}

TEST(V4l2Source, TimeoutsWaitAndAStallReopensTheCamera) {
  FakeCamera cam;
  V4l2Settings s;
  auto source = Open(cam, s);
  ASSERT_TRUE(source);
  Frame f;
  const StampNs start = cam.now;
  int calls = 0;
  while (cam.opens < 2 && calls < 100) {
    ASSERT_EQ(*(*source)->Next(f), SourceStatus::kWaiting);
    ++calls;
  }
  EXPECT_EQ(cam.opens, 2);
  // Each call waited one poll timeout; the reopen came after the stall time plus the back-off.
  EXPECT_GE(double(cam.now - start) * 1e-9, s.stall_s);
  EXPECT_LE(double(cam.now - start) * 1e-9,
            s.stall_s + s.reopen_min_s + 2 * s.poll_timeout_ms * 1e-3);
  ASSERT_TRUE(cam.Produce(9));
  ASSERT_EQ(*(*source)->Next(f), SourceStatus::kFrame);
}

TEST(V4l2Source, UnplugAndReturnWithBackOff) {
  FakeCamera cam;
  V4l2Settings s;
  auto source = Open(cam, s);
  ASSERT_TRUE(source);
  Frame f;
  ASSERT_TRUE(cam.Produce(1));
  ASSERT_EQ(*(*source)->Next(f), SourceStatus::kFrame);
  cam.present = false;  // unplugged
  cam.open_times.clear();
  for (int i = 0; i < 200; ++i) ASSERT_EQ(*(*source)->Next(f), SourceStatus::kWaiting);
  ASSERT_GE(cam.open_times.size(), 3u);
  for (size_t i = 2; i < cam.open_times.size(); ++i) {
    const double gap = double(cam.open_times[i] - cam.open_times[i - 1]) * 1e-9;
    const double before = double(cam.open_times[i - 1] - cam.open_times[i - 2]) * 1e-9;
    EXPECT_GE(gap + 1e-3, std::min(before, s.reopen_max_s)) << "attempt " << i;
    EXPECT_LE(gap, s.reopen_max_s + s.poll_timeout_ms * 1e-3 + 1e-3) << "attempt " << i;
  }
  cam.present = true;  // plugged back in
  int waits = 0;
  while (!cam.streaming && waits < 200) {
    ASSERT_EQ(*(*source)->Next(f), SourceStatus::kWaiting);
    ++waits;
  }
  ASSERT_TRUE(cam.streaming);
  ASSERT_TRUE(cam.Produce(2));
  ASSERT_EQ(*(*source)->Next(f), SourceStatus::kFrame);
  EXPECT_EQ(f.image.at(0, 0), 2);
  EXPECT_EQ(f.index, 1);
}

TEST(V4l2Source, AbsentCameraIsAClearError) {
  auto source = OpenV4l2Source("/dev/video-kobito-absent", SmallCamera(), {}, SystemV4l2Device());
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().message(),
            "/dev/video-kobito-absent: cannot open the camera: No such file or directory");
}

TEST(V4l2Source, IdentityIsTheCardNameAndTheUsbSerial) {
  FakeCamera cam;
  cam.card = "HD Pro Webcam C920";
  cam.serial = "A1B2C3D4";
  FakeDevice device(cam);
  auto id = QueryV4l2Identity("/dev/video-fake", device);
  ASSERT_TRUE(id) << id.error().message();
  EXPECT_EQ(id->card, "HD Pro Webcam C920");
  EXPECT_EQ(id->serial, "A1B2C3D4");
  EXPECT_EQ(cam.opens, 1);
  EXPECT_EQ(cam.closes, 1);  // asked and closed again, not left streaming

  cam.present = false;
  id = QueryV4l2Identity("/dev/video-fake", device);
  ASSERT_FALSE(id);
  EXPECT_EQ(id.error().message(),
            "/dev/video-fake: cannot open the camera: No such file or directory");
}

}  // namespace
}  // namespace kobito::tracking
