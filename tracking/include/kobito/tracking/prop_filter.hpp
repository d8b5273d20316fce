// The prop state the simulation consumes: the can's filtered pose in the table frame, its
// velocities, and whether it is tracked and held, stamped with the frame's exposure time.
#pragma once

#include <optional>

#include "kobito/config/types.hpp"
#include "kobito/tracking/tracking_def.hpp"

namespace kobito::tracking {

struct PropState {
  StampNs stamp_ns = 0;   // exposure time of the frame this state derives from
  Pose T_table_can;       // filtered; held at the last value while not measured
  glm::dvec3 v_m_s{0};    // linear velocity, table frame
  glm::dvec3 w_rad_s{0};  // angular velocity, table frame
  bool tracked = false;   // measured within the last hold_s
  bool held = false;      // lifted above the table by more than held_above_m
  bool ever_seen = false;
  double unseen_s = 0;  // time since the last measurement
};

// One Euro filter (Casiez, Roussel, Vogel 2012) on position and rotation: smooth when slow,
// little lag when fast. A measurement after the can was lost restarts the filter there.
class PropFilter {
 public:
  PropFilter(const PropSettings& settings, double resting_height_m);
  // `measured` is this frame's T_table_can, or nullopt when the can was not seen.
  const PropState& Update(StampNs stamp_ns, const std::optional<Pose>& measured);
  const PropState& state() const { return state_; }

 private:
  PropSettings settings_;
  double resting_height_m_;
  PropState state_;
  Pose last_raw_;  // the previous measurement and its stamp
  StampNs last_raw_ns_ = 0;
  glm::dvec3 dp_{0};  // filtered derivatives
  glm::dvec3 dr_{0};
};

}  // namespace kobito::tracking
