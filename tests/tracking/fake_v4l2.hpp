// A scripted fake camera behind the V4l2Device seam (v4l2_source.hpp), for the V4L2 source's
// tests and those of what checks the camera in use (kobito run).
#pragma once

#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <deque>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "kobito/tracking/v4l2_source.hpp"

namespace kobito::test_support {

using tracking::V4l2Device;

constexpr int kW = 64, kH = 48;

inline CameraModel SmallCamera() {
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
  std::string card = "Fake Camera";          // VIDIOC_QUERYCAP's card name
  std::string serial;                        // its USB serial ("" when it has none)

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
        std::snprintf(reinterpret_cast<char*>(cap->card), sizeof cap->card, "%s",
                      cam_.card.c_str());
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
  std::string UsbSerial(const std::string&) override { return cam_.serial; }

 private:
  FakeCamera& cam_;
};

}  // namespace kobito::test_support
