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
#include "kobito/runtime/prop_drive_limits.hpp"
#include "kobito/runtime/prop_drive_protocol.hpp"
#include "kobito/runtime/prop_drive_transport.hpp"

namespace kobito::runtime {

// config/default/prop_drive.toml, [device], [link] and [safety].
struct PropDriveSettings {
  bool enabled = true;  // false: visual-only without looking for a device
  std::uint16_t vid = 0x1209, pid = 0x0001;
  std::string serial;  // empty: the first device with vid:pid

  int command_period_ms = 10;    // a new setpoint this often while moving
  int heartbeat_ms = 50;         // some frame at least this often (the device's watchdog is longer)
  int telemetry_period_ms = 10;  // asked of the device in HELLO
  int telemetry_timeout_ms = 300;  // no telemetry for this long: the link is restarted
  int transfer_timeout_ms = 20;    // a bulk transfer waits at most this long
  int hello_timeout_ms = 250;      // per HELLO; three unanswered ones give the device up
  int reconnect_ms = 500;          // look for the device this often while there is none

  double margin_m = 0.06;         // workspace: the table top minus this on every side
  double speed_m_s = 0.3;         // setpoints, and the stage's speed ceiling in SET_TARGET
  double accel_m_s2 = 1.5;        // setpoints
  double servo_accel_m_s2 = 3.0;  // the stage's acceleration ceiling in SET_TARGET (>= accel_m_s2)
  double tracking_stale_s = 0.25;

  PropDeviceMatch match() const { return {vid, pid, serial}; }
};

// The simulated device ([sim] in prop_drive.toml): stage dynamics and the can its magnet drags.
struct SimDeviceDef {
  glm::dvec2 travel_min_m{-0.6, -0.4}, travel_max_m{0.6, 0.4};  // stage frame
  double speed_m_s = 0.5;                                       // the stage's own limits
  double accel_m_s2 = 4.0;
  double lag_s = 0.015;  // first-order lag of the stage behind its reference
  int watchdog_ms = 200;
  prop::FirmwareVersion firmware{0, 1, 0};
  // The can on the table top.
  double can_friction = 0.3;          // Coulomb, can on table
  double magnet_pull_n = 2.0;         // the magnet presses the can onto the table this hard
  double magnet_stiffness_n_m = 400;  // shear force per metre of offset from the magnet
  double magnet_damping_n_s_m = 6;
  double magnet_max_force_n = 3.0;  // beyond this shear the can slips on the magnet
  double magnet_range_m = 0.02;     // offsets beyond this: the magnet does not hold the can
  // Where the simulated stage is mounted (not in the file: the truth a calibration must find).
  StageTransform T_table_stage;
};

struct PropDriveConfig {
  PropDriveSettings drive;
  SimDeviceDef sim;
};

// Reads prop_drive.toml; errors name file:line and field (unknown fields are errors).
Result<PropDriveConfig> LoadPropDriveConfig(const std::filesystem::path& file);

// The limits the driver's SafetyLimiter enforces over `workspace` (WorkspaceFromTable).
SafetyLimits MakeSafetyLimits(const PropDriveSettings& s, const Workspace& workspace);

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
  std::uint16_t faults = 0;  // prop::FaultFlag bits
  prop::DeviceState device_state = prop::DeviceState::kIdle;
  std::uint32_t device_time_ms = 0;
  prop::FirmwareVersion firmware;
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
  prop::DecoderCounters received;     // the device's bytes as the host decoded them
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

}  // namespace kobito::runtime
