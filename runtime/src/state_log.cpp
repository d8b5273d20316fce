#include "kobito/runtime/state_log.hpp"

#include <fmt/format.h>

#include "kobito/config/json_writer.hpp"

namespace kobito::runtime {
namespace {

using json::Json;

// Every number of the state log with 6 decimals, written without spaces.
constexpr json::Style kStyle{.layout = json::Layout::kCompact, .decimals = 6};

Json Vec(const glm::dvec3& v) { return {v.x, v.y, v.z}; }
Json Quat(const glm::dquat& q) { return {q.w, q.x, q.y, q.z}; }

Json Can(const sim::CanView& c) {
  // A scripted (kinematic) can stands for a tracked one; the sim has nobody holding it.
  return {{"p", Vec(c.T_table_can.p)},
          {"q", Quat(c.T_table_can.q)},
          {"tracked", c.mode == CanMode::kKinematic},
          {"held", false}};
}

}  // namespace

Result<std::string> StateLogHeader(const std::string& scenario, const sim::World& world,
                                   std::uint64_t seed) {
  const WorldDef& d = world.def();
  auto text = json::Write({{"format", "kobito-state-log"},
                           {"version", kStateLogVersion},
                           {"scenario", scenario},
                           {"seed", seed},
                           {"tick_hz", d.tick_hz},
                           {"substeps", d.substeps},
                           {"kobitos", world.kobito_count()},
                           {"cans", world.can_count()}},
                          kStyle);
  if (!text) return Fail("the state log's header: " + text.error().where, text.error().what);
  return text;
}

Result<std::string> StateLogLine(const sim::World& world, const KobitoPoses& poses) {
  Json line = {{"t", world.time_s()}, {"frame", world.tick()}};
  if (world.can_count() > 0) line["can"] = Can(world.can(0));
  if (world.can_count() > 1) {
    Json& cans = line["cans"] = Json::array();
    for (int i = 0; i < world.can_count(); ++i) cans.push_back(Can(world.can(i)));
  }
  Json& kobitos = line["kobitos"] = Json::array();
  for (int i = 0; i < world.kobito_count(); ++i) {
    const sim::KobitoView& k = world.kobito(i);
    const animation::Animator& a = poses.animator(i);
    kobitos.push_back({{"id", i},
                       {"p", Vec(k.T_table_body.p)},
                       {"q", Quat(k.T_table_body.q)},
                       {"v", Vec(k.v_m_s)},
                       {"w", Vec(k.w_rad_s)},
                       {"posture", sim::Name(k.ai.posture)},
                       {"action", ActionName(k.ai.action)},
                       {"set", a.set_name()},
                       {"k", {a.k()[0], a.k()[1], a.k()[2], a.k()[3]}}});
  }
  return json::Write(line, kStyle, fmt::format("the state log: tick {}", world.tick()));
}

}  // namespace kobito::runtime
