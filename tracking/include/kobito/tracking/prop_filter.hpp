// The prop state the simulation consumes: the can's filtered pose in the table frame at the
// exposure time of the frame it derives from, its velocities, and whether it is tracked and held.
#pragma once

#include <optional>

#include "kobito/config/types.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::tracking {

struct PropState {
  StampNs stamp_ns = 0;   // exposure time of the frame this state derives from
  Pose T_table_can;       // filtered, at stamp_ns; held at the last value while not measured
  glm::dvec3 v_m_s{0};    // linear velocity, table frame
  glm::dvec3 w_rad_s{0};  // angular velocity, table frame
  bool tracked = false;   // measured within the last hold_s
  bool held = false;      // lifted above the table by more than held_above_m
  bool ever_seen = false;
  double unseen_s = 0;  // time since the last measurement
};

// Where the filter expects the can at a later time, and how sure it is (one standard deviation
// per axis: metres of position, radians of rotation).
struct PropPrediction {
  Pose T_table_can;
  double sigma_m = 0;
  double sigma_rad = 0;
};

// Constant-velocity Kalman filters on position and on rotation (error state: a rotation vector in
// the table frame), driven by the exposure stamps, so the state is the can's pose at the frame's
// exposure and does not trail a moving can. Noise is isotropic, so each filter's covariance is
// one 2x2 matrix (value, rate) shared by the three axes. An innovation beyond innovation_gate
// standard deviations (a start, a stop, a push) inflates the covariance until it is explained:
// quiet at rest, on the measurement within a frame after a change of motion, no overshoot.
// A measurement after the can was lost restarts the filter there.
class PropFilter {
 public:
  PropFilter(const PropSettings& settings, double resting_height_m);
  // `measured` is this frame's T_table_can, or nullopt when the can was not seen.
  const PropState& Update(StampNs stamp_ns, const std::optional<Pose>& measured);
  const PropState& state() const { return state_; }
  // The state carried forward to `stamp_ns` at constant velocity (only while tracked).
  PropPrediction Predict(StampNs stamp_ns) const;

  // The covariance of one axis of (value, rate) and its constant-velocity step.
  struct Covariance {
    double vv = 0, vr = 0, rr = 0;
    Covariance Predicted(double dt_s, double accel_psd) const;
  };

 private:
  PropSettings settings_;
  double resting_height_m_;
  PropState state_;
  StampNs last_measured_ns_ = 0;
  Covariance P_pos_, P_rot_;
  glm::dvec3 v_m_s_{0}, w_rad_s_{0};  // the filters' rates (the state reports 0 while unseen)
};

}  // namespace kobito::tracking
