// Per-run statistics of a simulation, observed tick by tick: what `kobito sim` prints and
// replay's summary.json reports.
#pragma once

#include <vector>

#include "kobito/sim/world.hpp"

namespace kobito::runtime {

struct KobitoStats {
  double distance_m = 0.0;  // walked on the table plane by the feet
  int falls = 0;            // entries into settle
  int standups = 0;         // stand-ups that reached normal
  int pushes = 0;           // entries into push
  double max_abs_pitch_deg = 0.0;
  double max_abs_roll_deg = 0.0;
};

class SimStats {
 public:
  // Call once after each tick.
  void Observe(const sim::World& world);
  const std::vector<KobitoStats>& kobitos() const { return kobitos_; }
  double can_travel_m() const { return can_travel_m_; }  // can 0, on the table plane

 private:
  std::vector<KobitoStats> kobitos_;
  std::vector<sim::KobitoView> last_;
  glm::dvec3 last_can_{0.0};
  bool has_last_can_ = false;
  double can_travel_m_ = 0.0;
};

}  // namespace kobito::runtime
