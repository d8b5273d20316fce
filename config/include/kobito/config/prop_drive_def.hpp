// The prop drive's file (config/default/prop_drive.toml, docs/prop-drive.md): the device, the
// link's timing, the safety limits, and the simulated device. Every value is the file's.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <glm/vec2.hpp>
#include <string>

#include "kobito/config/error.hpp"
#include "kobito/config/stage_transform.hpp"

namespace kobito {

// [device], [link] and [safety]: the driver's settings.
struct PropDriveSettings {
  bool enabled = false;  // false: visual-only without looking for a device
  std::uint16_t vid = 0, pid = 0;
  std::string serial;  // empty: the first device with vid:pid

  int command_period_ms = 0;     // a new setpoint this often while moving
  int heartbeat_ms = 0;          // some frame at least this often (the device's watchdog is longer)
  int telemetry_period_ms = 0;   // asked of the device in HELLO
  int telemetry_timeout_ms = 0;  // no telemetry for this long: the link is restarted
  int transfer_timeout_ms = 0;   // a bulk transfer waits at most this long
  int hello_timeout_ms = 0;      // per HELLO
  int hello_tries = 0;           // unanswered HELLOs that give the device up
  int reconnect_ms = 0;          // look for the device this often while there is none

  double margin_m = 0;          // workspace: the table top minus this on every side
  double speed_m_s = 0;         // setpoints, and the stage's speed ceiling in SET_TARGET
  double accel_m_s2 = 0;        // setpoints
  double servo_accel_m_s2 = 0;  // the stage's acceleration ceiling in SET_TARGET (>= accel_m_s2)
  double tracking_stale_s = 0;

  bool operator==(const PropDriveSettings&) const = default;
};

// [sim]: the simulated device's stage dynamics and the can its magnet drags.
struct SimDeviceDef {
  glm::dvec2 travel_min_m{0.0}, travel_max_m{0.0};  // stage frame
  double speed_m_s = 0;                             // the stage's own limits
  double accel_m_s2 = 0;
  double lag_s = 0;     // first-order lag of the stage behind its reference
  double rest_m_s = 0;  // slower than this the stage reports itself at rest
  int watchdog_ms = 0;
  std::array<int, 3> firmware{};  // major (0..255), minor (0..255), patch (0..65535)
  // The can on the table top.
  double can_friction = 0;          // Coulomb, can on table
  double magnet_pull_n = 0;         // the magnet presses the can onto the table this hard
  double magnet_stiffness_n_m = 0;  // shear force per metre of offset from the magnet
  double magnet_damping_n_s_m = 0;
  double magnet_max_force_n = 0;  // beyond this shear the can slips on the magnet
  double magnet_range_m = 0;      // offsets beyond this: the magnet does not hold the can
  // Where the simulated stage is mounted (not in the file: the truth a calibration must find;
  // identity unless a test or `kobito calibrate actuator --sim` sets it).
  StageTransform T_table_stage;

  bool operator==(const SimDeviceDef&) const = default;
};

struct PropDriveDef {
  PropDriveSettings drive;
  SimDeviceDef sim;

  bool operator==(const PropDriveDef&) const = default;
};

// The embedded default: prop_drive.toml of DefaultDataDir().
std::filesystem::path DefaultPropDriveFile();

// Reads `file` over DefaultPropDriveFile() (a field the file leaves out is the default file's);
// errors name file:line and field (unknown fields are errors).
Result<PropDriveDef> LoadPropDriveDef(const std::filesystem::path& file);

}  // namespace kobito
