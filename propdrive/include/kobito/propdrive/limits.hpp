// Host-side safety of the prop drive (docs/prop-drive.md, "Safety"): every command the driver
// sends passes through a SafetyLimiter, whatever the simulation asks for. The limiter turns a
// desired can position into a setpoint that moves inside the workspace (table top minus a margin)
// no faster than the speed limit and with no more than the acceleration limit, and that stops
// (magnet off) when the target is not a number or the tracking it came from is stale.
#pragma once

#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <limits>
#include <optional>

#include "kobito/config/error.hpp"
#include "kobito/config/prop_drive_def.hpp"
#include "kobito/config/stage_transform.hpp"
#include "kobito/propdrive/protocol.hpp"

namespace kobito::propdrive {

// An axis-aligned rectangle of the table top, table frame x and z, metres.
struct Workspace {
  glm::dvec2 min_xz_m{0.0};
  glm::dvec2 max_xz_m{0.0};

  glm::dvec2 Clamp(glm::dvec2 p_xz_m) const;  // the nearest point inside (p must be finite)
  bool Contains(glm::dvec2 p_xz_m) const;
};

// The table top (world.toml table.size_m: x width, z depth, centred on the origin) minus
// `margin_m` on every side; fails when the margin leaves nothing.
Result<Workspace> WorkspaceFromTable(const glm::dvec3& table_size_m, double margin_m);

// T_table_stage (kobito/config/stage_transform.hpp), shared with the actuator calibration.
using kobito::StageTransform;

struct SafetyLimits {
  Workspace workspace;
  double speed_m_s = 0.3;          // setpoint speed, table frame
  double accel_m_s2 = 1.5;         // change of the setpoint velocity
  double tracking_stale_s = 0.25;  // targets from an older can pose stop the drive
};

// What the simulation wants of the real can.
struct CanTarget {
  glm::dvec2 p_xz_m{0.0};                                            // table frame x and z
  double speed_limit_m_s = std::numeric_limits<double>::infinity();  // SafetyLimits apply anyway
  bool magnet = true;           // false: let go of the can (the stage still moves to p_xz_m)
  double tracking_age_s = 0.0;  // age of the tracked can pose the target was computed from
};

enum LimitFlag : std::uint8_t {
  kLimitClamped = 1u << 0,   // the target was outside the workspace: its nearest point was used
  kLimitInvalid = 1u << 1,   // the target had a NaN or infinite coordinate or speed: stopping
  kLimitStale = 1u << 2,     // the tracking was older than tracking_stale_s (or NaN): stopping
  kLimitNoTarget = 1u << 3,  // nothing asked yet: holding still, magnet off
};

// One setpoint for the device, table frame. It and the point the device extrapolates from it
// (p + v * h for h up to wire::kExtrapolateMs) are inside the workspace, |v| <= speed_m_s, and
// |v - previous v| <= accel_m_s2 * dt.
struct LimitedCommand {
  glm::dvec2 p_xz_m{0.0};
  glm::dvec2 v_xz_m_s{0.0};
  bool magnet = false;
  std::uint8_t flags = 0;  // LimitFlag bits
};

class SafetyLimiter {
 public:
  // Asserts the limits are positive and finite. Starts at rest at the workspace's centre.
  explicit SafetyLimiter(const SafetyLimits& limits);

  // At rest at `p_xz_m` (clamped into the workspace; a non-finite one keeps the last setpoint),
  // e.g. where the stage reports itself after a (re)connect.
  void Reset(glm::dvec2 p_xz_m);
  // Moves the setpoint by `dt_s` (clamped to 0..0.1 s; NaN counts as 0) towards `target`.
  // Without a target, or an invalid or stale one, it brakes to rest and the magnet is off.
  LimitedCommand Step(const std::optional<CanTarget>& target, double dt_s);
  const LimitedCommand& last() const { return last_; }
  const SafetyLimits& limits() const { return limits_; }
  // Where setpoints go: the workspace less a sliver (1.3 mm at 1.5 m/s^2) that keeps the device's
  // extrapolation inside it while the setpoint brakes at an edge.
  const Workspace& reach() const { return reach_; }

 private:
  SafetyLimits limits_;
  Workspace reach_;
  LimitedCommand last_;
};

// The limits the driver's SafetyLimiter enforces over `workspace` (WorkspaceFromTable): the
// settings' [safety].
SafetyLimits MakeSafetyLimits(const PropDriveSettings& s, const Workspace& workspace);

}  // namespace kobito::propdrive
