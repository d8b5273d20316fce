#include "kobito/config/kobito_def.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/reader.hpp"

namespace kobito {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The bounds of kobito.toml's quantities (a character a few cm tall), in one place. Model units
// (a length of 5 cm, 10 g, 1 s) put every dynamic constant of the paper between 0.1 and 1000.
Range Gain() { return {.min = 0.0, .max = 1e4}; }  // model units
Range PositiveGain() { return {.min = 0.0, .max = 1e4, .min_open = true}; }
Range Body() { return Between(-1.0, 1.0); }      // m, in the body frame
Range Distance() { return Between(0.0, 10.0); }  // m, on the table
Range Friction() { return Between(0.0, 10.0); }  // coefficient

ConvexShapeDef ReadShape(TableReader t) {
  ConvexShapeDef s;
  for (const std::string& name : t.StringList("collides_with")) {
    if (name == "table")
      s.collides_with |= static_cast<unsigned>(Partner::kTable);
    else if (name == "can")
      s.collides_with |= static_cast<unsigned>(Partner::kCan);
    else if (name == "kobito")
      s.collides_with |= static_cast<unsigned>(Partner::kKobito);
    else
      t.Error("collides_with",
              fmt::format("unknown partner '{}' (expected table, can, kobito)", name));
  }
  s.points_m = t.Vec3List("points_m", Body());
  if (t.ok()) {
    if (auto why = CheckConvexHull(s.points_m)) t.Error("points_m", *why);
  }
  return s;
}

// A row of Table 2 as printed (model units), in SI.
ActionGains ReadAction(TableReader t, const ModelUnits& u) {
  return {.v0_m_s = t.Number("v0", Between(-1e3, 1e3)) * u.speed_m_s(),
          .w0_rad_s = t.Number("w0", Between(-1e3, 1e3)) / u.time_s,
          .f0_n = t.Number("f0", PositiveGain()) * u.force_n(),
          .n0_nm = t.Number("n0", PositiveGain()) * u.torque_nm()};
}

double Degrees(TableReader& t, std::string_view key, double max_deg = 180.0) {
  return t.Number(key, {.min = 0.0, .max = max_deg, .min_open = true}) * kDeg;
}

}  // namespace

std::optional<std::string> CheckConvexHull(const std::vector<glm::dvec3>& points) {
  const size_t n = points.size();
  if (n < 4) return fmt::format("a convex shape needs at least 4 points (got {})", n);
  double extent = 0.0;
  for (const auto& p : points) extent = std::max(extent, glm::length(p - points[0]));
  const double eps = 1e-9 * std::max(extent, 1e-3);
  // Brute-force hull: a triple spans a hull face when no point lies strictly above its plane.
  std::vector<bool> on_hull(n, false);
  bool has_volume = false;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      for (size_t k = j + 1; k < n; ++k) {
        glm::dvec3 normal = glm::cross(points[j] - points[i], points[k] - points[i]);
        double len = glm::length(normal);
        if (len < eps * extent) continue;
        normal /= len;
        bool above = false, below = false;
        for (size_t m = 0; m < n; ++m) {
          double d = glm::dot(points[m] - points[i], normal);
          above |= d > eps;
          below |= d < -eps;
        }
        if (above && below) continue;
        if (above || below) has_volume = true;
        on_hull[i] = on_hull[j] = on_hull[k] = true;
      }
  if (!has_volume) return std::string("the points lie in one plane: the shape has no volume");
  for (size_t m = 0; m < n; ++m) {
    if (on_hull[m]) continue;
    return fmt::format(
        "point {} lies inside the hull of the others: the shape as written is not convex", m);
  }
  return std::nullopt;
}

std::filesystem::path DefaultCharacterFile() { return DefaultDataDir() / "kobito.toml"; }

Result<CharacterDef> LoadCharacterDef(const std::filesystem::path& file) {
  auto doc = LoadTomlOver(DefaultCharacterFile(), file);
  if (!doc) return std::unexpected(doc.error());
  TableReader root = doc->root();
  CharacterDef c;
  c.name = root.String("name");

  // The one place model units become SI: every dynamic constant below is multiplied by its
  // dimension's unit (ModelUnits). Lengths and angles are read as they are.
  TableReader units = root.Table("units");
  ModelUnits& u = c.units;
  u.length_m = units.Number("length_m", {.min = 0.0, .max = 100.0, .min_open = true});
  u.time_s = units.Number("time_s", {.min = 0.0, .max = 100.0, .min_open = true});
  u.mass_kg = units.Number("mass_kg", {.min = 0.0, .max = 1e3, .min_open = true});
  u.gravity = units.Number("gravity", {.min = 0.0, .max = 1e3, .min_open = true});
  c.gravity_m_s2 = {0.0, -u.gravity_m_s2(), 0.0};
  const double force = u.force_n(), torque = u.torque_nm(), speed = u.speed_m_s(),
               per_s = 1.0 / u.time_s;

  TableReader body = root.Table("body");
  c.mass_kg = body.Number("mass", {.min = 0.0, .max = 1e3, .min_open = true}) * u.mass_kg;
  c.inertia_kg_m2 = body.Vec3("inertia", PositiveGain()) * (u.mass_kg * u.length_m * u.length_m);
  c.com_m = body.Vec3("com_m", Body());
  c.height_m = body.Number("height_m", {.min = 0.0, .max = 1.0, .min_open = true});
  c.friction_standing = body.Number("friction_standing", Friction());
  c.friction_moving = body.Number("friction_moving", Friction());
  c.restitution = body.Number("restitution", Between(0.0, 1.0));
  c.collision_margin_m = body.Number("collision_margin_m", Between(0.0, 0.01));

  TableReader shape = root.Table("shape");
  c.floor_contact = ReadShape(shape.Table("floor_contact"));
  c.can_contact = ReadShape(shape.Table("can_contact"));

  TableReader control = root.Table("control");
  c.kpf_n_s_per_m = control.Number("kpf", PositiveGain()) * force / speed;
  c.kpn_nm_s_per_rad = control.Number("kpn", PositiveGain()) * torque / per_s;
  c.push_point_from_top = control.Number("push_point_from_top", Between(0.0, 1.0));
  TableReader actions = control.Table("actions");
  c.walk = ReadAction(actions.Table("walk"), u);
  c.run = ReadAction(actions.Table("run"), u);
  c.turn_left = ReadAction(actions.Table("turn_left"), u);
  c.turn_right = ReadAction(actions.Table("turn_right"), u);
  c.push = ReadAction(actions.Table("push"), u);

  TableReader posture = control.Table("posture");
  PostureGains& g = c.posture;
  g.normal_pitch_stiffness_nm_per_rad = posture.Number("normal_pitch_stiffness", Gain()) * torque;
  g.balance_pitch_gain_n_per_rad = posture.Number("balance_pitch_gain", Gain()) * force;
  g.balance_velocity_gain_n_s_per_m =
      posture.Number("balance_velocity_gain", Gain()) * force / speed;
  const std::string op = posture.String("balance_velocity_operator");
  if (op == "+" || op == "-")
    g.balance_velocity_sign = op == "+" ? 1.0 : -1.0;
  else if (posture.ok())
    posture.Error("balance_velocity_operator",
                  fmt::format("must be \"+\" or \"-\" (got \"{}\")", op));
  g.balance_rate_gain_n_s_per_rad = posture.Number("balance_rate_gain", Gain()) * force / per_s;
  g.settle_damping_n_s_per_m = posture.Number("settle_damping", Gain()) * force / speed;
  g.standup_stiffness_nm_per_rad = posture.Number("standup_stiffness", Gain()) * torque;
  g.standup_damping_nm_s_per_rad = posture.Number("standup_damping", Gain()) * torque / per_s;

  TableReader tr = root.Table("posture_transitions");
  PostureTransitions& p = c.transitions;
  const Range rate = PositiveGain();
  p.balance_enter_pitch = Degrees(tr, "balance_enter_pitch_deg");
  p.balance_exit_pitch = Degrees(tr, "balance_exit_pitch_deg");
  p.balance_exit_rate_rad_s = tr.Number("balance_exit_rate", rate) * per_s;
  p.balance_exit_speed_m_s = tr.Number("balance_exit_speed", rate) * speed;
  p.fall_pitch = Degrees(tr, "fall_pitch_deg");
  p.fall_roll = Degrees(tr, "fall_roll_deg", 90.0);
  p.balance_timeout_s = tr.Number("balance_timeout", rate) * u.time_s;
  p.balance_fall_speed_m_s = tr.Number("balance_fall_speed", rate) * speed;
  p.rest_speed_m_s = tr.Number("rest_speed", rate) * speed;
  p.rest_rate_rad_s = tr.Number("rest_rate", rate) * per_s;
  p.rest_time_s = tr.Number("rest_time", Gain()) * u.time_s;
  p.lying_roll_max = Degrees(tr, "lying_roll_max_deg", 90.0);
  p.lying_pitch_min = Degrees(tr, "lying_pitch_min_deg");
  p.lying_pitch_max = Degrees(tr, "lying_pitch_max_deg");
  p.leaning_roll_max = Degrees(tr, "leaning_roll_max_deg", 90.0);
  p.standup_done_pitch = Degrees(tr, "standup_done_pitch_deg");
  p.standup_done_roll = Degrees(tr, "standup_done_roll_deg", 90.0);
  p.standup_done_rate_rad_s = tr.Number("standup_done_rate", rate) * per_s;
  p.standup_timeout_s = tr.Number("standup_timeout", rate) * u.time_s;
  if (tr.ok() &&
      !(p.balance_exit_pitch < p.balance_enter_pitch && p.balance_enter_pitch < p.fall_pitch))
    tr.Error({}, "need balance_exit_pitch_deg < balance_enter_pitch_deg < fall_pitch_deg");

  TableReader b = root.Table("behaviour");
  BehaviourDef& h = c.behaviour;
  h.turn_enter = Degrees(b, "turn_enter_deg");
  h.turn_exit = Degrees(b, "turn_exit_deg");
  h.run_enter_m = b.Number("run_enter_m", {.min = 0.0, .max = 10.0, .min_open = true});
  h.run_exit_m = b.Number("run_exit_m", {.min = 0.0, .max = 10.0, .min_open = true});
  h.push_max_heading = Degrees(b, "push_max_heading_deg");
  h.touch_distance_m = b.Number("touch_distance_m", Distance());
  h.edge_margin_m = b.Number("edge_margin_m", Distance());
  h.edge_lookahead_m = b.Number("edge_lookahead_m", Distance());
  if (b.ok() && !(h.turn_exit < h.turn_enter))
    b.Error("turn_exit_deg", "must be below turn_enter_deg");
  if (b.ok() && !(h.run_exit_m < h.run_enter_m)) b.Error("run_exit_m", "must be below run_enter_m");

  if (auto err = doc->Finish()) return std::unexpected(*err);
  return c;
}

}  // namespace kobito
