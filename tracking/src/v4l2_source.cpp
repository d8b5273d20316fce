#include "kobito/tracking/v4l2_source.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <thread>
#include <vector>

#include "kobito/tracking/cv_util.hpp"

namespace kobito::tracking {
namespace {

class SystemDevice final : public V4l2Device {
 public:
  int Open(const std::string& path) override {
    const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    return fd < 0 ? -errno : fd;
  }
  void Close(int fd) override { ::close(fd); }
  int Ioctl(int fd, unsigned long request, void* arg) override {
    int r;
    do r = ::ioctl(fd, request, arg);
    while (r < 0 && errno == EINTR);
    return r < 0 ? -errno : 0;
  }
  int Poll(int fd, int timeout_ms) override {
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    if (r < 0) return errno == EINTR ? 0 : -errno;
    if (r > 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL))) return -ENODEV;
    return r;
  }
  void* Map(int fd, std::size_t length, std::int64_t offset) override {
    void* p = ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, off_t(offset));
    return p == MAP_FAILED ? nullptr : p;
  }
  void Unmap(void* address, std::size_t length) override { ::munmap(address, length); }
  void Sleep(int ms) override { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }
  StampNs Now() override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  // /dev/videoN (or a /dev/v4l/by-id link to it) -> /sys/class/video4linux/videoN/device, the
  // USB interface; the USB device above it has the serial.
  std::string UsbSerial(const std::string& path) override {
    std::error_code ec;
    const std::filesystem::path node = std::filesystem::canonical(path, ec);
    if (ec) return "";
    const std::filesystem::path interface = std::filesystem::canonical(
        std::filesystem::path("/sys/class/video4linux") / node.filename() / "device", ec);
    if (ec) return "";
    std::ifstream in(interface.parent_path() / "serial");
    std::string serial;
    std::getline(in, serial);
    return serial;
  }
};

class V4l2Source final : public FrameSource {
 public:
  V4l2Source(std::string path, const CameraModel& camera, const V4l2Settings& settings,
             std::unique_ptr<V4l2Device> device)
      : path_(std::move(path)),
        camera_(camera),
        settings_(settings),
        dev_(std::move(device)),
        backoff_s_(settings.reopen_min_s) {}
  ~V4l2Source() override { Shut(); }
  bool stamps_are_exposures() const override { return true; }

  // Opens and starts streaming; on failure everything opened is closed again.
  Result<void> Start() {
    fd_ = dev_->Open(path_);
    if (fd_ < 0) {
      const int err = -fd_;
      fd_ = -1;
      return Fail(path_, fmt::format("cannot open the camera: {}", std::strerror(err)));
    }
    auto r = Configure();
    if (!r) Shut();
    last_frame_ns_ = dev_->Now();
    return r;
  }

  Result<SourceStatus> Next(Frame& out) override {
    const StampNs now = dev_->Now();
    if (fd_ < 0) {
      if (now < next_reopen_ns_) {
        dev_->Sleep(int(
            std::min<StampNs>((next_reopen_ns_ - now) / 1'000'000 + 1, settings_.poll_timeout_ms)));
        return SourceStatus::kWaiting;
      }
      if (!Start()) {
        backoff_s_ = std::min(settings_.reopen_max_s, backoff_s_ * 2);
        next_reopen_ns_ = now + StampNs(backoff_s_ * 1e9);
        return SourceStatus::kWaiting;
      }
      backoff_s_ = settings_.reopen_min_s;
    }
    const int ready = dev_->Poll(fd_, settings_.poll_timeout_ms);
    if (ready < 0) return Lose(now);
    if (ready == 0) {
      if (double(dev_->Now() - last_frame_ns_) * 1e-9 > settings_.stall_s) return Lose(now);
      return SourceStatus::kWaiting;
    }
    // Drain the queue: the newest frame wins, older ones go straight back to the driver.
    v4l2_buffer newest{};
    bool have = false;
    for (;;) {
      v4l2_buffer b{};
      b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      b.memory = V4L2_MEMORY_MMAP;
      const int r = dev_->Ioctl(fd_, VIDIOC_DQBUF, &b);
      if (r == -EAGAIN) break;
      if (r < 0) return Lose(now);
      if (b.index >= buffers_.size()) return Lose(now);
      if (have && dev_->Ioctl(fd_, VIDIOC_QBUF, &newest) < 0) return Lose(now);
      newest = b;
      have = true;
    }
    if (!have) return SourceStatus::kWaiting;
    const bool converted = Convert(newest, out.image);
    if (dev_->Ioctl(fd_, VIDIOC_QBUF, &newest) < 0) return Lose(now);
    if (!converted) return SourceStatus::kWaiting;  // a corrupt frame: skip it
    last_frame_ns_ = dev_->Now();
    out.index = index_++;
    out.stamp_ns =
        (newest.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC
            ? StampNs(newest.timestamp.tv_sec) * 1'000'000'000 +
                  StampNs(newest.timestamp.tv_usec) * 1000
            : last_frame_ns_;
    return SourceStatus::kFrame;
  }

 private:
  struct Buffer {
    void* data = nullptr;
    std::size_t length = 0;
  };

  Result<void> Configure() {
    v4l2_capability cap{};
    if (dev_->Ioctl(fd_, VIDIOC_QUERYCAP, &cap) < 0)
      return Fail(path_, "not a V4L2 device (VIDIOC_QUERYCAP failed)");
    const std::uint32_t caps =
        cap.capabilities & V4L2_CAP_DEVICE_CAPS ? cap.device_caps : cap.capabilities;
    if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING))
      return Fail(path_, "not a video capture device with streaming I/O");
    // YUYV first (grey is its Y bytes, nothing to decode), then MJPEG.
    pixel_format_ = 0;
    for (std::uint32_t want :
         {std::uint32_t(V4L2_PIX_FMT_YUYV), std::uint32_t(V4L2_PIX_FMT_MJPEG)}) {
      v4l2_format f{};
      f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      f.fmt.pix.width = std::uint32_t(camera_.width_px);
      f.fmt.pix.height = std::uint32_t(camera_.height_px);
      f.fmt.pix.pixelformat = want;
      f.fmt.pix.field = V4L2_FIELD_NONE;
      if (dev_->Ioctl(fd_, VIDIOC_S_FMT, &f) == 0 && f.fmt.pix.pixelformat == want &&
          int(f.fmt.pix.width) == camera_.width_px && int(f.fmt.pix.height) == camera_.height_px) {
        pixel_format_ = want;
        bytes_per_line_ = f.fmt.pix.bytesperline ? f.fmt.pix.bytesperline : f.fmt.pix.width * 2;
        break;
      }
    }
    if (!pixel_format_)
      return Fail(path_, fmt::format("the camera offers neither YUYV nor MJPEG at {}x{}",
                                     camera_.width_px, camera_.height_px));
    if (settings_.fps > 0) {
      // Best effort: a camera that cannot keep the rate keeps its own.
      v4l2_streamparm parm{};
      parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      parm.parm.capture.timeperframe = {1000, std::uint32_t(std::lround(settings_.fps * 1000))};
      dev_->Ioctl(fd_, VIDIOC_S_PARM, &parm);
    }
    // Lock what the camera lets us lock; a camera without a control simply keeps it.
    for (auto [id, value] : {std::pair{V4L2_CID_EXPOSURE_AUTO, int(V4L2_EXPOSURE_MANUAL)},
                             {V4L2_CID_FOCUS_AUTO, 0},
                             {V4L2_CID_AUTO_WHITE_BALANCE, 0}}) {
      v4l2_control c{std::uint32_t(id), value};
      dev_->Ioctl(fd_, VIDIOC_S_CTRL, &c);
    }
    v4l2_requestbuffers req{};
    req.count = std::uint32_t(settings_.buffers);
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    if (dev_->Ioctl(fd_, VIDIOC_REQBUFS, &req) < 0 || req.count < 2)
      return Fail(path_, "the camera gives no mmap streaming buffers");
    for (std::uint32_t i = 0; i < req.count; ++i) {
      v4l2_buffer b{};
      b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      b.memory = V4L2_MEMORY_MMAP;
      b.index = i;
      if (dev_->Ioctl(fd_, VIDIOC_QUERYBUF, &b) < 0) return Fail(path_, "VIDIOC_QUERYBUF failed");
      void* p = dev_->Map(fd_, b.length, b.m.offset);
      if (!p) return Fail(path_, "cannot map a streaming buffer");
      buffers_.push_back({p, b.length});
      if (dev_->Ioctl(fd_, VIDIOC_QBUF, &b) < 0) return Fail(path_, "VIDIOC_QBUF failed");
    }
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (dev_->Ioctl(fd_, VIDIOC_STREAMON, &type) < 0) return Fail(path_, "VIDIOC_STREAMON failed");
    return {};
  }

  bool Convert(const v4l2_buffer& b, GrayImage& out) {
    const auto* data = static_cast<const std::uint8_t*>(buffers_[b.index].data);
    const std::size_t used = std::min<std::size_t>(b.bytesused, buffers_[b.index].length);
    out.width = camera_.width_px;
    out.height = camera_.height_px;
    out.pixels.resize(std::size_t(out.width) * out.height);
    if (pixel_format_ == V4L2_PIX_FMT_YUYV) {
      if (used < std::size_t(bytes_per_line_) * (out.height - 1) + std::size_t(out.width) * 2)
        return false;
      for (int y = 0; y < out.height; ++y) {
        const std::uint8_t* row = data + std::size_t(y) * bytes_per_line_;
        std::uint8_t* dst = out.pixels.data() + std::size_t(y) * out.width;
        for (int x = 0; x < out.width; ++x) dst[x] = row[2 * x];
      }
      return true;
    }
    try {
      const cv::Mat jpeg(1, int(used), CV_8UC1, const_cast<std::uint8_t*>(data));
      cv::Mat view = View(out);
      cv::Mat decoded = cv::imdecode(jpeg, cv::IMREAD_GRAYSCALE);
      if (decoded.cols != out.width || decoded.rows != out.height) return false;
      decoded.copyTo(view);
      return true;
    } catch (const cv::Exception&) {
      return false;
    }
  }

  SourceStatus Lose(StampNs now) {
    Shut();
    next_reopen_ns_ = now + StampNs(backoff_s_ * 1e9);
    return SourceStatus::kWaiting;
  }

  void Shut() {
    if (fd_ < 0) return;
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    dev_->Ioctl(fd_, VIDIOC_STREAMOFF, &type);
    for (const Buffer& b : buffers_) dev_->Unmap(b.data, b.length);
    buffers_.clear();
    dev_->Close(fd_);
    fd_ = -1;
  }

  std::string path_;
  CameraModel camera_;
  V4l2Settings settings_;
  std::unique_ptr<V4l2Device> dev_;
  int fd_ = -1;
  std::uint32_t pixel_format_ = 0;
  std::uint32_t bytes_per_line_ = 0;
  std::vector<Buffer> buffers_;
  std::int64_t index_ = 0;
  StampNs last_frame_ns_ = 0;
  StampNs next_reopen_ns_ = 0;
  double backoff_s_;
};

}  // namespace

std::unique_ptr<V4l2Device> SystemV4l2Device() { return std::make_unique<SystemDevice>(); }

Result<V4l2Identity> QueryV4l2Identity(const std::string& path, V4l2Device& device) {
  const int fd = device.Open(path);
  if (fd < 0) return Fail(path, fmt::format("cannot open the camera: {}", std::strerror(-fd)));
  v4l2_capability cap{};
  const int r = device.Ioctl(fd, VIDIOC_QUERYCAP, &cap);
  device.Close(fd);
  if (r < 0) return Fail(path, "not a V4L2 device (VIDIOC_QUERYCAP failed)");
  const auto* card = reinterpret_cast<const char*>(cap.card);
  return V4l2Identity{std::string(card, strnlen(card, sizeof cap.card)), device.UsbSerial(path)};
}

Result<std::unique_ptr<FrameSource>> OpenV4l2Source(const std::string& path,
                                                    const CameraModel& camera,
                                                    const V4l2Settings& settings,
                                                    std::unique_ptr<V4l2Device> device) {
  auto source = std::make_unique<V4l2Source>(path, camera, settings, std::move(device));
  if (auto r = source->Start(); !r) return std::unexpected(r.error());
  return source;
}

}  // namespace kobito::tracking
