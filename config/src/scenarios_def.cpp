#include "kobito/config/scenarios_def.hpp"

#include <fmt/format.h>

#include "kobito/config/reader.hpp"

namespace kobito {

Result<const ScenarioDef*> ScenarioSet::Find(const std::string& name) const {
  std::string known;
  for (const auto& s : scenarios) {
    if (s.name == name) return &s;
    known += (known.empty() ? "" : ", ") + s.name;
  }
  return Fail("--scenario", fmt::format("unknown scenario '{}' (known: {})", name, known));
}

namespace {

// The bounds of scenarios.toml's quantities, in one place: a run of at most a week on a table.
Range Position() { return Between(-10.0, 10.0); }  // m, table frame
Range Seconds() { return {.min = 0.0, .max = 7 * 24 * 3600.0, .min_open = true}; }

}  // namespace

Result<ScenarioSet> LoadScenarioSet(const std::filesystem::path& file) {
  auto doc = LoadToml(file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  ScenarioSet set;
  set.jitter_mm = root.Number("jitter_mm", Between(0.0, 1000.0));
  set.jitter_deg = root.Number("jitter_deg", Between(0.0, 180.0));
  for (const std::string& name : root.Keys()) {
    if (name == "jitter_mm" || name == "jitter_deg") continue;
    TableReader t = root.Table(name);
    ScenarioDef s;
    s.name = name;
    s.description = t.String("description");
    s.seconds = t.Number("seconds", Seconds());
    for (TableReader k : t.TableArray("kobito")) {
      KobitoSpawnDef d;
      d.p_m = k.Vec3("p_m", Position());
      d.yaw_deg = k.NumberOr("yaw_deg", 0.0, Between(-360, 360));
      d.pitch_deg = k.NumberOr("pitch_deg", 0.0, Between(-360, 360));
      d.roll_deg = k.NumberOr("roll_deg", 0.0, Between(-360, 360));
      const std::string behaviour = k.Choice("behaviour", {"seek_can", "stand", "limp"});
      d.behaviour = behaviour == "stand"  ? Behaviour::kStand
                    : behaviour == "limp" ? Behaviour::kLimp
                                          : Behaviour::kSeekCan;
      s.kobitos.push_back(d);
    }
    for (TableReader c : t.TableArray("can")) {
      CanSpawnDef d;
      d.mode = c.Choice("mode", {"dynamic", "kinematic"}) == "kinematic" ? CanMode::kKinematic
                                                                         : CanMode::kDynamic;
      d.p_m = c.Vec3("p_m", Position());
      for (TableReader w : c.TableArray("waypoints")) {
        WaypointDef wp{.t_s = w.Number("t_s", Between(0.0, Seconds().max)),
                       .p_m = w.Vec3("p_m", Position())};
        if (w.ok() && !d.waypoints.empty() && !(wp.t_s > d.waypoints.back().t_s))
          w.Error("t_s", "waypoint times must increase");
        d.waypoints.push_back(wp);
      }
      if (c.ok() && d.mode == CanMode::kDynamic && !d.waypoints.empty())
        c.Error("waypoints", "only a kinematic can follows waypoints");
      s.cans.push_back(d);
    }
    if (t.Has("crowd")) {
      TableReader c = t.Table("crowd");
      s.crowd =
          CrowdDef{.count = c.Integer("count", Between(1, 100000)),
                   .spacing_m = c.Number("spacing_m", {.min = 0.0, .max = 10.0, .min_open = true}),
                   .kobitos_per_can = c.Integer("kobitos_per_can", Between(1, 100000))};
    }
    if (t.ok() && s.kobitos.empty() && !s.crowd)
      t.Error({}, "a scenario needs a kobito or a crowd");
    set.scenarios.push_back(std::move(s));
  }
  if (auto err = doc->Finish()) return std::unexpected(*err);
  return set;
}

}  // namespace kobito
