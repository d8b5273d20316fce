// The rigid-body world (Bullet): the table top, cans and Kobitos, stepped at a fixed rate.
// One Tick() is one runtime update (WorldDef::tick_hz) made of WorldDef::substeps physics steps;
// the character AI decides once per tick and its control forces are recomputed every step.
// Deterministic: no clock, no threads, bodies stepped in creation order.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/config/kobito_def.hpp"
#include "kobito/config/scenarios_def.hpp"
#include "kobito/config/types.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/sim/character_ai.hpp"
#include "kobito/sim/prop_coupling.hpp"

namespace kobito::sim {

struct KobitoView {
  Pose T_table_body;        // body frame: origin at the feet, y up, z forward
  glm::dvec3 v_m_s{0.0};    // centre-of-mass velocity, table frame
  glm::dvec3 w_rad_s{0.0};  // angular velocity, table frame
  AiState ai;
  bool touching_can = false;
};

struct CanView {
  Pose T_table_can;  // centre of the cube
  glm::dvec3 v_m_s{0.0};
  glm::dvec3 w_rad_s{0.0};
  CanMode mode = CanMode::kDynamic;
};

// Numerical blow-ups and escapes, each fixed by putting the body back at its spawn pose.
struct ResetCounts {
  std::int64_t kobitos = 0;  // NaN or runaway speed, or fell off the table
  std::int64_t cans = 0;     // a dynamic can: the same, or fell off the table
};

// A push on a Kobito (the force experiment, shared/METHOD.md 5.1): the impulse `impulse_n_s`
// (table frame) through the point `at_body_m` (body frame), given all at once at the next physics
// step (duration_s = 0) or as a constant force spread over duration_s.
struct KobitoPush {
  glm::dvec3 at_body_m{0.0};
  glm::dvec3 impulse_n_s{0.0};
  double duration_s = 0.0;
};

class World {
 public:
  // Fails if the definitions cannot make a world (e.g. a table too small for the can).
  static Result<World> Create(const WorldDef& world, const CharacterDef& character);
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  ~World();

  // Adds a Kobito at rest; returns its id (0, 1, ... in creation order).
  int AddKobito(const Pose& T_table_body, Behaviour behaviour);
  // Adds a can; a kinematic can holds this pose until SetCanTarget.
  int AddCan(const Pose& T_table_can, CanMode mode);
  // A kinematic can moves to this pose over the next tick, reaching it at the tick's end; its
  // velocity is derived from that motion, so contacts feel it. Ignored for dynamic cans.
  void SetCanTarget(int can, const Pose& T_table_can);

  // Couples a kinematic can to the prop drive (docs/prop-coupling.md): from now on the contact
  // impulses the Kobitos exert on it push a virtual can (WorldDef::coupling), whose motion is the
  // actuator's target; the can itself still follows SetCanTarget (the tracked pose). Starts
  // yielded; the virtual can stops at `reach`, where the actuator can take the can. Off unless
  // called: a can that is not driven behaves exactly as before.
  void EnableDrive(int can, const DriveReach& reach);
  // A driven can's latest camera frame (once per frame, before the ticks that follow it).
  void ObserveCan(int can, const TrackedCan& seen);
  // A driven can's virtual can and drive state, as of the last Tick().
  const DriveView& drive(int can) const;

  // Pushes Kobito `kobito` from the next Tick on (several pushes add up).
  void Push(int kobito, const KobitoPush& push);

  void Tick();

  int kobito_count() const;
  int can_count() const;
  const KobitoView& kobito(int id) const;
  const CanView& can(int id) const;
  std::int64_t tick() const;  // ticks done
  double time_s() const;      // tick() / tick_hz
  const ResetCounts& resets() const;
  const WorldDef& def() const;

 private:
  struct Impl;
  explicit World(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace kobito::sim
