// The prop drive's coupling (docs/prop-coupling.md): a virtual can, pushed by the contact impulses
// the Kobitos exert on the kinematic (tracked) can, whose motion is the actuator's target; and the
// state machine that yields the drive to the tracked can when a visitor holds, blocks or lifts it.
// Pure: no Bullet, no clock (times are simulation seconds, World::time_s()); allocation-free after
// construction; deterministic.
#pragma once

#include <cstdint>
#include <glm/vec2.hpp>
#include <string_view>
#include <vector>

#include "kobito/config/types.hpp"
#include "kobito/config/world_def.hpp"

namespace kobito::sim {

enum class DriveState {
  kDriving,  // the virtual can is the actuator's target
  kYielded,  // the tracked pose rules; no target
};
std::string_view Name(DriveState s);  // "driving", "yielded"

// The tracked can at one camera frame: tracking's PropState in plain values.
struct TrackedCan {
  double t_s = 0.0;       // the frame's exposure, on the simulation's clock (World::time_s())
  Pose T_table_can;       // centre of the cube
  glm::dvec3 v_m_s{0.0};  // table frame
  bool tracked = false;   // measured recently (false: lost)
  bool held = false;      // the tracker's "lifted by a visitor"
};

// The virtual can and what the actuator gets.
struct DriveView {
  DriveState state = DriveState::kYielded;
  // The virtual can: resting on the table (centre at half the edge above it), turned only about y.
  // Always finite. Yielded, it sits at the last good tracked pose.
  Pose T_table_can;
  glm::dvec2 v_m_s{0.0};        // (x, z), table frame
  double yaw_rate_rad_s = 0.0;  // about the table's y
  // The Kobitos' push on the can over the last tick (mean contact force, x and z), N.
  glm::dvec2 push_n{0.0};
  // Commanded-vs-tracked distance (x, z) at the last frame, m: how far the real can lags or is
  // held.
  double departure_m = 0.0;
  std::int64_t yields = 0;    // driving -> yielded transitions
  std::int64_t rejected = 0;  // non-finite frames or impulses ignored, virtual-can blow-ups reset

  bool has_target() const { return state == DriveState::kDriving; }
};

// Where the actuator can put the can's centre, table frame (x, z): the prop drive's workspace.
struct DriveReach {
  glm::dvec2 min_xz_m{0.0}, max_xz_m{0.0};
};

class PropCoupling {
 public:
  // Starts yielded at `T_table_can` (put on the table); drives once the tracked can has rested.
  // The virtual can stops at `reach`'s edges as at a wall; it weighs WorldDef::can_mass_kg under
  // the world's gravity `gravity_m_s2` (m/s^2, the Kobitos' world: its friction is on their scale).
  PropCoupling(const WorldDef& world, double gravity_m_s2, const Pose& T_table_can,
               const DriveReach& reach);

  // The latest camera frame; runs the state machine (departure, lift, loss; rest before resume).
  void Observe(const TrackedCan& seen);
  // One physics step of dt_s with the Kobitos' contact impulses on the can: linear (x, z), N s,
  // and angular about the can's centre (y), N m s. Moves the virtual can while driving.
  void Step(const glm::dvec2& impulse_n_s, double angular_impulse_n_m_s, double dt_s);
  // After each tick ending at t_s: records the commanded pose, yields when frames stopped.
  void EndTick(double t_s);

  const DriveView& view() const { return view_; }

 private:
  struct Commanded {
    double t_s;
    glm::dvec2 p_m;
  };
  bool Lifted(const TrackedCan& seen) const;
  bool Usable(const TrackedCan& seen) const;  // finite, on the table top
  glm::dvec2 CommandedAt(double t_s) const;
  void Snap(const Pose& T_table_can);
  void Yield();
  void UpdatePose();

  CouplingDef def_;
  double half_edge_m_;
  glm::dvec2 table_half_m_;
  DriveReach reach_;
  double mass_kg_, inertia_kg_m2_;
  double weight_n_;                 // m g: the friction's normal force
  double friction_radius_m_;        // friction torque / friction force of a spinning square base
  double max_speed_m_s_;            // faster is a blow-up
  glm::dvec2 p_m_{0.0};             // virtual can (x, z)
  double yaw_rad_ = 0.0;            // about y, from q_base_
  glm::dquat q_base_{1, 0, 0, 0};   // levelled orientation at the last snap
  std::vector<Commanded> history_;  // ring, one entry per tick, sized at construction
  std::size_t history_next_ = 0, history_size_ = 0;
  glm::dvec2 tick_impulse_n_s_{0.0};
  double tick_s_ = 0.0;  // physics time stepped in this tick
  bool seen_any_ = false;
  double last_frame_t_s_ = 0.0;
  double departed_since_s_ = -1.0;  // < 0: not departed
  double resting_since_s_ = -1.0;   // < 0: not resting
  DriveView view_;
};

}  // namespace kobito::sim
