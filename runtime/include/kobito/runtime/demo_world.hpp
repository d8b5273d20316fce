// The demo world of `kobito demo`: the state of the real can when there is no real can. The can
// rests on the table where it was last put, or a scripted visitor holds it (now and then picks it
// up, pokes a Kobito with it and puts it down somewhere free), or the pointer drags it. Every
// camera frame the demo asks it where the can is; the synthetic camera renders the can there and
// the frame goes through the real pipeline (detection, poses, sim) like a live one. The script's
// numbers are data (config/default/visitor.toml: kobito/config/visitor_def.hpp, docs/demo.md).
// Deterministic: the same seed and the same Kobito poses at the same frame times give the same can
// poses.
#pragma once

#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include "kobito/config/types.hpp"
#include "kobito/config/visitor_def.hpp"

namespace kobito::runtime {

// Who has the can.
enum class CanHolder { kTable, kVisitor, kPointer };

// What the visitor is doing; kAway while the can rests.
enum class VisitorPhase {
  kAway,
  kPickUp,       // lifting the can straight up to carry height
  kCarry,        // to the swing's start beside the chosen Kobito
  kLower,        // down to poke height there
  kSwing,        // at poke speed into the Kobito's head
  kHold,         // still, where the swing ended
  kRetract,      // back out, at poke height
  kRaise,        // up to carry height
  kCarryToSpot,  // over the chosen put-down spot
  kPutDown,      // lowering onto the table (back up if a Kobito comes close)
};

class DemoWorld {
 public:
  DemoWorld(const VisitorDef& def, const DemoGeometry& geometry);

  // While set, the pointer holds the can at this table point: the can follows it along the table,
  // lifted by drag_lift_m, and the visitor lets go; on release (nullopt) the can rests there.
  void SetPointer(const std::optional<glm::dvec3>& held_at_table);

  // While the can rests on the table something else may move it (the demo's prop drive): it rests
  // at T_table_can now. Ignored while the visitor or the pointer has it.
  void MovedOnTable(const Pose& T_table_can);

  // Advances to time t_s (the camera frame's time, non-decreasing) given every Kobito's body pose
  // (table frame, feet origin); returns the can's pose, table frame, centre of the cube.
  const Pose& Update(double t_s, std::span<const Pose> T_table_kobitos);

  const Pose& T_table_can() const { return can_; }
  CanHolder holder() const;
  VisitorPhase phase() const { return phase_; }
  // The Kobito the current visit is for; -1 while away.
  int target_kobito() const { return target_; }

 private:
  double Uniform(double lo, double hi);
  glm::dvec2 CentreOf(const Pose& T_table_kobito) const;  // body centre, x z
  bool Upright(const Pose& T_table_kobito) const;
  bool InArea(glm::dvec2 p) const;
  bool OnTable(glm::dvec2 p) const;
  double Clearance(glm::dvec2 p, std::span<const Pose> kobitos, int except) const;
  bool StartVisit(std::span<const Pose> kobitos);
  glm::dvec2 ChooseDirection(std::span<const Pose> kobitos);
  glm::dvec2 ChooseSpot(std::span<const Pose> kobitos);
  // Moves the can towards `target` by at most speed * dt; true once there.
  bool MoveTo(const glm::dvec3& target, double speed_m_s);
  void Rest(double next_visit_s);

  VisitorDef def_;
  DemoGeometry geometry_;
  std::mt19937_64 rng_;
  Pose can_;
  std::optional<glm::dvec3> pointer_;
  bool dragged_ = false;
  double t_s_ = 0.0, dt_s_ = 0.0;
  VisitorPhase phase_ = VisitorPhase::kAway;
  double phase_start_s_ = 0.0;
  double next_visit_s_ = 0.0;
  std::vector<int> round_;  // this round's order of Kobitos to visit
  size_t round_next_ = 0;
  int target_ = -1;
  glm::dvec2 direction_{0.0};  // from the Kobito towards the swing's start
  glm::dvec3 hit_m_{0.0};      // where the swing ended
  glm::dvec2 spot_m_{0.0};     // where the can is put down
};

}  // namespace kobito::runtime
