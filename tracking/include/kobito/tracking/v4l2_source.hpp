// Cameras through V4L2: mmap streaming, the newest frame wins, YUYV or MJPEG, poll with a
// timeout, exposure/focus/white balance locked where the camera has the controls, and a lost or
// stalled camera reopened with back-off while Next() keeps returning kWaiting.
// The system calls go through V4l2Device, the seam the tests script a fake camera behind.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "kobito/tracking/frame_source.hpp"

namespace kobito::tracking {

struct V4l2Settings {
  int buffers = 4;             // mmap buffers requested (2-4 keeps latency low)
  double fps = 0;              // frame rate asked of the camera (0: its default); it may give less
  int poll_timeout_ms = 100;   // one Next() waits at most this long for a frame
  double stall_s = 1.0;        // no frame for this long: the camera is reopened
  double reopen_min_s = 0.25;  // back-off between reopen attempts, doubling up to max
  double reopen_max_s = 4.0;
};

// The calls the source makes; each returns what the system call would (negative errno on failure).
class V4l2Device {
 public:
  virtual ~V4l2Device() = default;
  virtual int Open(const std::string& path) = 0;  // fd (opened non-blocking) or -errno
  virtual void Close(int fd) = 0;
  virtual int Ioctl(int fd, unsigned long request, void* arg) = 0;  // 0 or -errno
  virtual int Poll(int fd, int timeout_ms) = 0;  // > 0 readable, 0 timeout, -errno
  virtual void* Map(int fd, std::size_t length, std::int64_t offset) = 0;  // null on failure
  virtual void Unmap(void* address, std::size_t length) = 0;
  virtual void Sleep(int ms) = 0;
  virtual StampNs Now() = 0;  // steady_clock ns
  // The USB serial number of the camera at `path` (sysfs); "" when it has none or is not USB.
  virtual std::string UsbSerial(const std::string& path) = 0;
};

std::unique_ptr<V4l2Device> SystemV4l2Device();

// Which physical camera is at a device path: what tells one camera from another of the model.
struct V4l2Identity {
  std::string card;    // VIDIOC_QUERYCAP's card name, as `v4l2-ctl --info` prints it
  std::string serial;  // USB serial number; "" when the camera has none
};

// Opens `path` briefly (without streaming) to ask it; an error names the path.
Result<V4l2Identity> QueryV4l2Identity(const std::string& path, V4l2Device& device);

// Opens `path` (e.g. /dev/video0) at the camera model's size. Failing to open it now is an error
// (a camera absent at start is a configuration problem); losing it later is not.
Result<std::unique_ptr<FrameSource>> OpenV4l2Source(const std::string& path,
                                                    const CameraModel& camera,
                                                    const V4l2Settings& settings,
                                                    std::unique_ptr<V4l2Device> device);

}  // namespace kobito::tracking
