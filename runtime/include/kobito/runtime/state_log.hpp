// The state log (shared/DESIGN.md, "State log"): JSON Lines, a header line then one object per
// simulation tick, positions in the table frame in metres. Fixed-point formatting, so two runs
// that compute the same numbers write the same bytes.
#pragma once

#include <cstdint>
#include <string>

#include "kobito/runtime/kobito_poses.hpp"
#include "kobito/sim/world.hpp"

namespace kobito::runtime {

inline constexpr int kStateLogVersion = 1;

// {"format": "kobito-state-log", "version": 1, "scenario": ..., "tick_hz": ..., ...}
std::string StateLogHeader(const std::string& scenario, const sim::World& world,
                           std::uint64_t seed);

// One tick's line, without the trailing newline. "can" is can 0 (absent without cans); with
// more than one can, "cans" lists them all. Each Kobito's "set" and "k" (x, z, theta_x, theta_z;
// radians) come from `poses`, updated for this tick.
std::string StateLogLine(const sim::World& world, const KobitoPoses& poses);

}  // namespace kobito::runtime
