// The byte link to a prop-drive device: the seam between the driver (drive.hpp) and USB.
// OpenLibusbTransport() (libusb_transport.hpp) is the real one; the simulated device has an
// in-process one with fault injection (sim_bus.hpp).
//
// Threading: a transport is used by one thread at a time (the driver's).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "kobito/config/error.hpp"

namespace kobito::propdrive {

// Which device to use: serial empty means any device with this VID and PID.
struct PropDeviceMatch {
  std::uint16_t vid = 0;
  std::uint16_t pid = 0;
  std::string serial;
};

struct PropDeviceInfo {
  std::uint16_t vid = 0;
  std::uint16_t pid = 0;
  std::string serial;  // the USB serial-number string ("" if the device has none)
  std::string port;    // where it is plugged in, e.g. "usb 1-3.2"; identifies it while plugged
};

// "1209:0001 serial K-0042 at usb 1-3.2", for messages.
std::string Describe(const PropDeviceInfo& d);

enum class IoStatus {
  kOk,
  kTimeout,   // nothing (or only part) moved within the timeout; the link is still up
  kNoDevice,  // the device is gone (unplugged, reset): close and look for it again
  kError,     // any other failure of this transfer
};

struct IoResult {
  IoStatus status = IoStatus::kOk;
  std::size_t bytes = 0;    // moved, also on kTimeout
  const char* detail = "";  // static text naming the failure (e.g. "LIBUSB_ERROR_PIPE")
};

struct HotplugEvent {
  enum class Kind { kArrived, kLeft };
  Kind kind = Kind::kArrived;
  std::uint16_t vid = 0, pid = 0;
  std::string port;  // as PropDeviceInfo::port
};

class PropTransport {
 public:
  virtual ~PropTransport() = default;

  // The devices plugged in now that match, ordered by port.
  virtual Result<std::vector<PropDeviceInfo>> Enumerate(const PropDeviceMatch& match) = 0;
  // Opens `device` (one Enumerate returned), closing any other first. The error names the device
  // and what to do (e.g. missing permissions: the udev rule in docs/prop-drive.md).
  virtual Result<void> Open(const PropDeviceInfo& device) = 0;
  virtual void Close() = 0;  // no-op when closed
  virtual bool is_open() const = 0;

  // One bulk OUT transfer of `bytes`, waiting at most `timeout_ms` (at least 1 ms is used).
  virtual IoResult Write(std::span<const std::uint8_t> bytes, int timeout_ms) = 0;
  // One bulk IN transfer into `buffer` (at least 512 bytes, a high-speed packet): returns as
  // soon as some bytes arrived, or after `timeout_ms` with none (kTimeout).
  virtual IoResult Read(std::span<std::uint8_t> buffer, int timeout_ms) = 0;

  // True when arrivals and departures are reported by PollEvents; otherwise the driver
  // enumerates every reconnect interval.
  virtual bool has_hotplug() const = 0;
  // Waits up to `timeout_ms` (0: does not wait) for hotplug events and appends them to `out`
  // (every USB device's: the driver picks its own by VID and PID).
  virtual void PollEvents(int timeout_ms, std::vector<HotplugEvent>& out) = 0;
};

}  // namespace kobito::propdrive
