// Small helpers shared by the prop drive's sources (not part of the public headers).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <limits>

#include "kobito/config/types.hpp"

namespace kobito::propdrive::detail {

inline constexpr StampNs kMs = 1'000'000;

inline StampNs SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Metres (or m/s) as whole micrometres on the wire, saturating at the i32 range.
inline std::int32_t Micro(double metres) {
  const double um = std::round(metres * 1e6);
  return std::int32_t(std::clamp(um, double(std::numeric_limits<std::int32_t>::min()),
                                 double(std::numeric_limits<std::int32_t>::max())));
}

inline glm::dvec2 ClampLength(glm::dvec2 v, double max_length) {
  const double n = glm::length(v);
  return n > max_length ? v * (max_length / n) : v;
}

}  // namespace kobito::propdrive::detail
