// The prop drive's settings (docs/prop-drive.md): config/default/prop_drive.toml read into the
// driver's settings and the simulated device's, and the safety limits they give.
#pragma once

#include <cstdint>
#include <filesystem>
#include <glm/vec2.hpp>
#include <string>

#include "kobito/config/error.hpp"
#include "kobito/config/types.hpp"
#include "kobito/propdrive/limits.hpp"
#include "kobito/propdrive/protocol.hpp"
#include "kobito/propdrive/transport.hpp"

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
  int hello_timeout_ms = 250;      // per HELLO
  int hello_tries = 0;             // unanswered HELLOs that give the device up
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
  double rest_m_s = 0;   // slower than this the stage reports itself at rest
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

}  // namespace kobito::runtime
