// The V4L2 source's logic against a scripted fake camera behind the V4l2Device seam: format
// fallback, newest frame wins with every buffer requeued, timeouts, unplug and return.
#include "kobito/tracking/v4l2_source.hpp"

#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <set>

namespace kobito::tracking {
namespace {

constexpr int kW = 64, kH = 48;

CameraModel SmallCamera() {
  CameraModel c;
  c.width_px = kW;
  c.height_px = kH;
  c.fx_px = c.fy_px = 50;
  c.cx_px = kW / 2.0;
  c.cy_px = kH / 2.0;
  return c;
}

// A camera driver in memory. Tests script it through the public fields.
struct FakeCamera {
  std::set<std::uint32_t> formats{V4L2_PIX_FMT_YUYV};
  bool present = true;
  std::vector<std::vector<std::uint8_t>> buffers;
  std::vector<bool> queued;
  std::deque<std::pair<std::uint32_t, std::uint32_t>> ready;  // buffer index, bytes used
  std::uint32_t format = 0;
  bool streaming = false;
  int opens = 0, closes = 0;
  std::vector<StampNs> open_times;
  StampNs now = 1'000'000'000;
  std::optional<v4l2_fract> time_per_frame;  // as set with VIDIOC_S_PARM

  // Fills a queued buffer with a frame of grey `value` (YUYV) or `jpeg` and marks it ready.
  bool Produce(std::uint8_t value, const std::vector<std::uint8_t>& jpeg = {}) {
    for (size_t i = 0; i < buffers.size(); ++i) {
      if (!queued[i]) continue;
      queued[i] = false;
      if (format == V4L2_PIX_FMT_YUYV) {
        for (size_t k = 0; k < size_t(kW) * kH * 2; ++k) buffers[i][k] = k % 2 ? 128 : value;
        ready.emplace_back(std::uint32_t(i), std::uint32_t(kW * kH * 2));
      } else {
        std::memcpy(buffers[i].data(), jpeg.data(), jpeg.size());
        ready.emplace_back(std::uint32_t(i), std::uint32_t(jpeg.size()));
      }
      return true;
    }
    return false;
  }
  size_t Queued() const { return size_t(std::count(queued.begin(), queued.end(), true)); }
};

class FakeDevice final : public V4l2Device {
 public:
  explicit FakeDevice(FakeCamera& cam) : cam_(cam) {}
  int Open(const std::string&) override {
    cam_.open_times.push_back(cam_.now);
    if (!cam_.present) return -ENOENT;
    ++cam_.opens;
    return 3;
  }
  void Close(int) override {
    ++cam_.closes;
    cam_.streaming = false;
    cam_.buffers.clear();
    cam_.queued.clear();
    cam_.ready.clear();
  }
  int Ioctl(int, unsigned long request, void* arg) override {
    if (!cam_.present) return -ENODEV;
    switch (request) {
      case VIDIOC_QUERYCAP: {
        auto* cap = static_cast<v4l2_capability*>(arg);
        cap->capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
        return 0;
      }
      case VIDIOC_S_FMT: {
        auto* f = static_cast<v4l2_format*>(arg);
        // Like a driver: an unsupported format is replaced by one it has.
        if (!cam_.formats.contains(f->fmt.pix.pixelformat))
          f->fmt.pix.pixelformat = *cam_.formats.begin();
        cam_.format = f->fmt.pix.pixelformat;
        f->fmt.pix.bytesperline = cam_.format == V4L2_PIX_FMT_YUYV ? kW * 2 : 0;
        return 0;
      }
      case VIDIOC_S_CTRL:
        return -EINVAL;  // a camera without these controls
      case VIDIOC_S_PARM:
        cam_.time_per_frame = static_cast<v4l2_streamparm*>(arg)->parm.capture.timeperframe;
        return 0;
      case VIDIOC_REQBUFS: {
        auto* r = static_cast<v4l2_requestbuffers*>(arg);
        cam_.buffers.assign(r->count, std::vector<std::uint8_t>(kW * kH * 2 + 4096));
        cam_.queued.assign(r->count, false);
        return 0;
      }
      case VIDIOC_QUERYBUF: {
        auto* b = static_cast<v4l2_buffer*>(arg);
        b->length = std::uint32_t(cam_.buffers[b->index].size());
        b->m.offset = b->index * 4096;
        return 0;
      }
      case VIDIOC_QBUF: {
        auto* b = static_cast<v4l2_buffer*>(arg);
        EXPECT_FALSE(cam_.queued[b->index]) << "buffer " << b->index << " queued twice";
        cam_.queued[b->index] = true;
        return 0;
      }
      case VIDIOC_DQBUF: {
        if (cam_.ready.empty()) return -EAGAIN;
        auto* b = static_cast<v4l2_buffer*>(arg);
        b->index = cam_.ready.front().first;
        b->bytesused = cam_.ready.front().second;
        b->flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
        b->timestamp.tv_sec = cam_.now / 1'000'000'000;
        b->timestamp.tv_usec = (cam_.now % 1'000'000'000) / 1000;
        cam_.ready.pop_front();
        return 0;
      }
      case VIDIOC_STREAMON:
        cam_.streaming = true;
        return 0;
      case VIDIOC_STREAMOFF:
        cam_.streaming = false;
        return 0;
      default:
        return -ENOTTY;
    }
  }
  int Poll(int, int timeout_ms) override {
    if (!cam_.present) return -ENODEV;
    if (cam_.ready.empty()) {
      cam_.now += StampNs(timeout_ms) * 1'000'000;
      return 0;
    }
    cam_.now += 1'000'000;
    return 1;
  }
  void* Map(int, std::size_t, std::int64_t offset) override {
    return cam_.buffers[size_t(offset / 4096)].data();
  }
  void Unmap(void*, std::size_t) override {}
  void Sleep(int ms) override { cam_.now += StampNs(ms) * 1'000'000; }
  StampNs Now() override { return cam_.now; }

 private:
  FakeCamera& cam_;
};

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
  EXPECT_EQ(f.stamp_ns, cam.now / 1000 * 1000);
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

}  // namespace
}  // namespace kobito::tracking
