// The state log (shared/DESIGN.md, "State log"): JSON Lines, a header line then one object per
// simulation tick, positions in the table frame in metres. Written by the JSON writer
// (kobito/config/json_writer.hpp) with 6 decimals, so two runs that compute the same numbers
// write the same bytes. A NaN or infinity is never written: the line is refused with an error
// naming the tick and the field ("the state log: tick 75: kobitos[1].q[0]: not a finite number").
#pragma once

#include <cstdint>
#include <string>

#include "kobito/runtime/kobito_poses.hpp"
#include "kobito/sim/world.hpp"

namespace kobito::runtime {

inline constexpr int kStateLogVersion = 1;

// {"format": "kobito-state-log", "version": 1, "scenario": ..., "tick_hz": ..., ...}
Result<std::string> StateLogHeader(const std::string& scenario, const sim::World& world,
                                   std::uint64_t seed);

// One tick's line, without the trailing newline. "can" is can 0 (absent without cans); with
// more than one can, "cans" lists them all. Each Kobito's "set" and "k" (x, z, theta_x, theta_z;
// radians) come from `poses`, updated for this tick.
Result<std::string> StateLogLine(const sim::World& world, const KobitoPoses& poses);

}  // namespace kobito::runtime
