// The prop drive's host driver (docs/prop-drive.md): finds the USB stage under the table by
// VID/PID/serial, speaks the protocol of docs/prop-drive-protocol.md with it on a thread of its
// own, reconnects after an unplug, and passes every target through the SafetyLimiter. Without a
// device the installation runs visual-only: the driver says so once and Status() tells.
//
// The frame loop calls SetTarget() and LatestTelemetry(): both take a short mutex, copy a few
// bytes, never wait for USB and never allocate.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <glm/vec2.hpp>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "kobito/config/error.hpp"
#include "kobito/config/types.hpp"
#include "kobito/propdrive/limits.hpp"
#include "kobito/propdrive/protocol.hpp"
#include "kobito/propdrive/transport.hpp"

namespace kobito::propdrive {

enum class PropDriveState {
  kDisabled,    // enabled = false in the config: visual-only
  kNoDevice,    // no device (yet, or it was lost): visual-only, looking for it
  kConnecting,  // opened, waiting for HELLO_REPLY and the first telemetry
  kConnected,   // the stage follows the targets
};
const char* StateName(PropDriveState s);  // "disabled", "no device", ...

// The newest telemetry, in the table frame.
struct PropTelemetry {
  bool valid = false;            // false until the first telemetry of the current connection
  StampNs received_ns = 0;       // driver clock when it arrived
  glm::dvec2 stage_p_xz_m{0.0};  // the magnet under the table top
  glm::dvec2 stage_v_xz_m_s{0.0};
  bool magnet_on = false;
  std::uint16_t faults = 0;  // wire::FaultFlag bits
  wire::DeviceState device_state = wire::DeviceState::kIdle;
  std::uint32_t device_time_ms = 0;
  wire::FirmwareVersion firmware;
  std::uint32_t acked_seq = 0;  // the last host frame the device accepted
  // The last setpoint sent, after the SafetyLimiter.
  glm::dvec2 command_p_xz_m{0.0};
  glm::dvec2 command_v_xz_m_s{0.0};
  bool command_magnet = false;
  std::uint8_t command_flags = 0;  // LimitFlag bits
};

struct PropDriveStatus {
  PropDriveState state = PropDriveState::kNoDevice;
  std::uint32_t connects = 0;         // sessions started (HELLO answered, telemetry flowing)
  std::uint32_t disconnects = 0;      // links lost or restarted
  wire::DecoderCounters received;     // the device's bytes as the host decoded them
  std::uint16_t device_rejected = 0;  // host frames the device rejected (from telemetry)
  std::uint64_t frames_sent = 0;
  std::uint64_t write_timeouts = 0;
  std::uint64_t clamped_ticks = 0;  // command ticks whose target was outside the workspace
  std::uint64_t invalid_ticks = 0;  // ... had a NaN/inf target: stopped
  std::uint64_t stale_ticks = 0;    // ... came from stale tracking: stopped

  bool visual_only() const { return state != PropDriveState::kConnected; }
};

// Where the driver's messages go (one line each, without a trailing newline).
using PropLog = std::function<void(std::string_view line)>;
PropLog StderrPropLog();  // "prop drive: ..." lines on stderr

class PropDrive {
 public:
  enum class Threading {
    kOwnThread,    // the link runs on the driver's thread with the steady clock
    kCallerSteps,  // the caller calls Step(now) (simulated time, with a transport that never waits)
  };

  // Checks the settings and the transform and starts. `transport` may be null only when the
  // settings disable the drive. `T_table_stage` maps stage positions to the table top.
  static Result<std::unique_ptr<PropDrive>> Start(const PropDriveSettings& settings,
                                                  const Workspace& workspace,
                                                  const StageTransform& T_table_stage,
                                                  std::unique_ptr<PropTransport> transport,
                                                  Threading threading, PropLog log);
  // Stops the stage and releases the magnet (when connected), closes the device, joins the thread.
  // Waits for a transfer in progress (at most the transfer timeout with libusb).
  ~PropDrive();
  PropDrive(const PropDrive&) = delete;
  PropDrive& operator=(const PropDrive&) = delete;

  // The newest wish wins; the driver sends it through the limiter every command period. The
  // target ages with the driver's clock from this call on: without new calls it goes stale and
  // the drive stops.
  void SetTarget(const CanTarget& target);
  // No target: the stage brakes to rest and the magnet is released.
  void ClearTarget();
  PropTelemetry LatestTelemetry() const;
  PropDriveStatus Status() const;
  // Threading::kCallerSteps only: one turn of the link at `now_ns`; does not wait.
  void Step(StampNs now_ns);

 private:
  struct Impl;
  explicit PropDrive(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace kobito::propdrive
