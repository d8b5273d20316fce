#include "kobito/runtime/state_log.hpp"

#include <fmt/format.h>

namespace kobito::runtime {
namespace {

void Vec(std::string& out, const glm::dvec3& v) {
  fmt::format_to(std::back_inserter(out), "[{:.6f},{:.6f},{:.6f}]", v.x, v.y, v.z);
}

void Quat(std::string& out, const glm::dquat& q) {
  fmt::format_to(std::back_inserter(out), "[{:.6f},{:.6f},{:.6f},{:.6f}]", q.w, q.x, q.y, q.z);
}

void Can(std::string& out, const sim::CanView& c) {
  out += "{\"p\":";
  Vec(out, c.T_table_can.p);
  out += ",\"q\":";
  Quat(out, c.T_table_can.q);
  // A scripted (kinematic) can stands for a tracked one; the sim has nobody holding it.
  fmt::format_to(std::back_inserter(out), ",\"tracked\":{},\"held\":false}}",
                 c.mode == CanMode::kKinematic);
}

}  // namespace

std::string StateLogHeader(const std::string& scenario, const sim::World& world,
                           std::uint64_t seed) {
  const WorldDef& d = world.def();
  return fmt::format(
      "{{\"format\":\"kobito-state-log\",\"version\":{},\"scenario\":\"{}\",\"seed\":{},"
      "\"tick_hz\":{},\"substeps\":{},\"kobitos\":{},\"cans\":{}}}",
      kStateLogVersion, scenario, seed, d.tick_hz, d.substeps, world.kobito_count(),
      world.can_count());
}

std::string StateLogLine(const sim::World& world, const KobitoPoses& poses) {
  std::string out;
  out.reserve(256 + 256 * size_t(world.kobito_count()));
  fmt::format_to(std::back_inserter(out), "{{\"t\":{:.6f},\"frame\":{}", world.time_s(),
                 world.tick());
  if (world.can_count() > 0) {
    out += ",\"can\":";
    Can(out, world.can(0));
  }
  if (world.can_count() > 1) {
    out += ",\"cans\":[";
    for (int i = 0; i < world.can_count(); ++i) {
      if (i) out += ',';
      Can(out, world.can(i));
    }
    out += ']';
  }
  out += ",\"kobitos\":[";
  for (int i = 0; i < world.kobito_count(); ++i) {
    const sim::KobitoView& k = world.kobito(i);
    if (i) out += ',';
    fmt::format_to(std::back_inserter(out), "{{\"id\":{},\"p\":", i);
    Vec(out, k.T_table_body.p);
    out += ",\"q\":";
    Quat(out, k.T_table_body.q);
    out += ",\"v\":";
    Vec(out, k.v_m_s);
    out += ",\"w\":";
    Vec(out, k.w_rad_s);
    const animation::Animator& a = poses.animator(i);
    fmt::format_to(std::back_inserter(out),
                   ",\"posture\":\"{}\",\"action\":\"{}\",\"set\":\"{}\",\"k\":[{:.6f},{:.6f},{:."
                   "6f},{:.6f}]}}",
                   sim::Name(k.ai.posture), sim::Name(k.ai.action), a.set_name(), a.k()[0],
                   a.k()[1], a.k()[2], a.k()[3]);
  }
  out += "]}";
  return out;
}

}  // namespace kobito::runtime
