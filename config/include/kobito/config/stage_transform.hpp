// T_table_stage: where the prop drive's stage is under the table (docs/prop-drive.md,
// "Calibration"). The runtime drives the stage through it; the actuator calibration fits it; the
// site calibration file stores it as a pose. It lives here so both can use it.
#pragma once

#include <glm/mat2x2.hpp>
#include <glm/vec2.hpp>

#include "kobito/config/error.hpp"
#include "kobito/config/types.hpp"

namespace kobito {

// Maps the stage's horizontal frame (x, y; metres) onto the table top (table x, z):
// p_table = A * p_stage + t. It comes from the actuator calibration; identity until there is one.
struct StageTransform {
  glm::dmat2 A{1.0};
  glm::dvec2 t{0.0};

  // Rotation by `angle_rad` (stage x towards table z), uniform `scale`, mirrored (stage y flipped
  // first, as for a stage mounted upside down) if asked, then offset by `t_m`.
  static StageTransform Similarity(double angle_rad, double scale, glm::dvec2 t_m,
                                   bool mirrored = false);
  // The horizontal part of a 3D pose of the stage in the table frame (stage z is its vertical:
  // down for a stage mounted upright under the table, up for one mounted upside down).
  static StageTransform FromPose(const Pose& T_table_stage);
  // The pose whose horizontal part this is, the stage's origin `height_m` along table y. A scale
  // other than 1 is dropped (a pose is rigid); A must not be singular.
  Pose ToPose(double height_m) const;
  // Fails unless A and t are finite and A keeps areas within 1e-3..1e3 (|det A|).
  Result<void> Check() const;

  glm::dvec2 ToTable(glm::dvec2 p_stage_m) const { return A * p_stage_m + t; }
  glm::dvec2 ToStage(glm::dvec2 p_table_xz_m) const;
  glm::dvec2 VelocityToTable(glm::dvec2 v_stage) const { return A * v_stage; }
  glm::dvec2 VelocityToStage(glm::dvec2 v_table) const;
  // The most a unit length on the stage stretches on the table (largest singular value of A):
  // a stage speed of s moves the magnet at most s * Stretch() over the table.
  double Stretch() const;

  bool operator==(const StageTransform&) const = default;
};

}  // namespace kobito
