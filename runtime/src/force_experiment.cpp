#include "kobito/runtime/force_experiment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "kobito/config/tilt.hpp"
#include "kobito/runtime/state_log.hpp"
#include "kobito/sim/scenario.hpp"

namespace kobito::runtime {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Horizontal unit vector `deg` from +z (the Kobito's forward) towards +x (its left).
glm::dvec3 Heading(double deg) { return {std::sin(deg * kDeg), 0.0, std::cos(deg * kDeg)}; }

double WrapDeg(double deg) { return std::remainder(deg, 360.0); }

}  // namespace

std::string ForceId(const Force& f) {
  return fmt::format("h{}-l{}-d{:03.0f}-{}", f.height, f.lateral, f.direction_deg,
                     f.strong ? "strong" : "weak");
}

std::vector<Condition> ExperimentGrid(const ExperimentDef& def, bool doubles) {
  std::vector<Condition> out;
  for (int h = 0; h < int(def.heights.size()); ++h)
    for (int l = 0; l < int(def.lateral.size()); ++l)
      for (double dir : def.directions_deg)
        for (bool strong : {false, true}) {
          Force f{.height = h, .lateral = l, .direction_deg = dir, .strong = strong};
          out.push_back({.id = "s-" + ForceId(f), .first = f, .second = std::nullopt});
        }
  if (!doubles) return out;
  // Doubles: first and second force at the middle height, on the centre line.
  const int mid_h = int(def.heights.size()) / 2, mid_l = int(def.lateral.size()) / 2;
  for (double dir : def.directions_deg)
    for (bool strong : {false, true})
      for (double interval : def.intervals_s)
        for (double dir2 : def.second_directions_deg)
          for (bool strong2 : def.second_strong) {
            Force a{.height = mid_h, .lateral = mid_l, .direction_deg = dir, .strong = strong};
            Force b{.height = mid_h, .lateral = mid_l, .direction_deg = dir2, .strong = strong2};
            out.push_back({.id = fmt::format("d-{}-{:.1f}s-{}", ForceId(a), interval, ForceId(b)),
                           .first = a,
                           .second = b,
                           .interval_s = interval});
          }
  return out;
}

sim::KobitoPush PushOf(const ExperimentDef& def, const CharacterDef& character,
                       const Force& force) {
  const glm::dvec3 d = Heading(force.direction_deg);
  const glm::dvec3 left(d.z, 0.0, -d.x);  // y x d: to the left of the force's line
  double half_width = 0.0, depth = 0.0;
  for (const auto* shape : {&character.floor_contact, &character.can_contact})
    for (const glm::dvec3& p : shape->points_m) {
      half_width = std::max(half_width, glm::dot(p, left));
      depth = std::max(depth, glm::dot(p, -d));
    }
  const glm::dvec3 at =
      left * (def.lateral[size_t(force.lateral)] * half_width) +
      glm::dvec3(0.0, def.heights[size_t(force.height)] * character.height_m, 0.0) - d * depth;
  return {.at_body_m = at,
          .impulse_n_s = d * (force.strong ? def.strong_n_s : def.weak_n_s),
          .duration_s = def.duration_s};
}

Result<RunLog> RunCondition(const SimData& data, const ExperimentDef& def,
                            const Condition& condition, std::uint64_t seed,
                            const TickObserver& observe) {
  ScenarioDef subject{.name = condition.id,
                      .description = "the force experiment's subject",
                      .seconds = def.settle_s + def.timeout_s,
                      .kobitos = {{.p_m = {0.0, 0.0, 0.0}, .behaviour = Behaviour::kStand}},
                      .cans = {},
                      .crowd = std::nullopt};
  auto run =
      sim::ScenarioRun::Create(data.world, data.character, data.scenarios, subject, {.seed = seed});
  if (!run) return std::unexpected(run.error());
  sim::World& world = run->mutable_world();
  KobitoPoses poses(data.animation);
  RunLog log{.lines = {}, .first_force_s = def.settle_s};
  auto header = StateLogHeader(condition.id, world, seed);
  if (!header) return std::unexpected(header.error());
  log.lines.push_back(std::move(*header));
  const double start_yaw = TiltOf(world.kobito(0).T_table_body.q).yaw_rad;
  // A force's impulse is given relative to the start heading (where the visitor stands).
  auto push = [&](const Force& f) {
    sim::KobitoPush p = PushOf(def, data.character, f);
    p.impulse_n_s = glm::angleAxis(start_yaw, glm::dvec3(0, 1, 0)) * p.impulse_n_s;
    world.Push(0, p);
  };
  const double hz = world.def().tick_hz;
  const auto first_tick = std::int64_t(std::llround(def.settle_s * hz));
  const auto second_tick =
      condition.second ? first_tick + std::int64_t(std::llround(condition.interval_s * hz)) : -1;
  const auto last_force_tick = std::max(first_tick, second_tick);
  const auto end_tick = first_tick + std::int64_t(std::llround(def.timeout_s * hz));
  const auto rest_ticks = std::int64_t(std::llround(def.rest_for_s * hz));
  std::int64_t resting = 0;
  for (std::int64_t tick = 0; tick < end_tick; ++tick) {
    if (tick == first_tick) push(condition.first);
    if (tick == second_tick) push(*condition.second);
    run->Tick();
    poses.Update(world);
    auto line = StateLogLine(world, poses);
    if (!line) return Fail(condition.id + ": " + line.error().where, line.error().what);
    log.lines.push_back(std::move(*line));
    if (observe) observe(world, poses);
    const sim::KobitoView& k = world.kobito(0);
    const bool still = k.ai.posture == sim::Posture::kNormal &&
                       glm::length(k.v_m_s) < def.rest_speed_m_s &&
                       glm::length(k.w_rad_s) < def.rest_rate_rad_s;
    resting = still ? resting + 1 : 0;
    if (tick > last_force_tick + 1 && resting >= rest_ticks) {
      log.rested = true;
      break;
    }
  }
  return log;
}

Result<Trajectory> ReadTrajectory(const std::filesystem::path& state_log, double first_force_s) {
  std::ifstream in(state_log);
  if (!in) return Fail(state_log.string(), "cannot read the state log");
  Trajectory out{.first_force_s = first_force_s, .samples = {}};
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (n == 1) continue;  // the header
    const auto j = nlohmann::json::parse(line, nullptr, false);
    const std::string where = fmt::format("{}:{}", state_log.string(), n);
    if (j.is_discarded() || !j.contains("kobitos") || j["kobitos"].empty())
      return Fail(where, "not a state-log line with a Kobito");
    try {
      const auto& k = j["kobitos"][0];
      auto v3 = [](const nlohmann::json& a) {
        return glm::dvec3(a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>());
      };
      out.samples.push_back(
          {.t_s = j.at("t").get<double>(),
           .p_m = v3(k.at("p")),
           .q = glm::dquat(k.at("q").at(0).get<double>(), k.at("q").at(1).get<double>(),
                           k.at("q").at(2).get<double>(), k.at("q").at(3).get<double>()),
           .v_m_s = v3(k.at("v")),
           .w_rad_s = v3(k.at("w")),
           .posture = k.at("posture").get<std::string>()});
    } catch (const nlohmann::json::exception& e) {
      return Fail(where, fmt::format("bad field: {}", e.what()));
    }
  }
  if (out.samples.empty()) return Fail(state_log.string(), "the state log has no ticks");
  return out;
}

namespace {

// The sample at the first force (the last one before it) and the start heading's frame.
struct Start {
  const Sample* at;
  glm::dvec3 forward, left;
  double yaw_deg;
};

Start StartOf(const Trajectory& run) {
  const Sample* s0 = &run.samples.front();
  for (const Sample& s : run.samples)
    if (s.t_s <= run.first_force_s + 1e-9) s0 = &s;
  const double yaw = TiltOf(s0->q).yaw_rad;
  return {s0, Heading(yaw / kDeg), Heading(yaw / kDeg + 90.0), yaw / kDeg};
}

}  // namespace

namespace {

// One of 8 sectors of a horizontal direction (forward, left: the start heading's frame).
std::string SectorOf(double fwd, double lft) {
  static constexpr const char* kSectors[] = {"forward", "forward-left", "left",  "back-left",
                                             "back",    "back-right",   "right", "forward-right"};
  const double a = std::atan2(lft, fwd) / kDeg;  // towards its left is positive
  return kSectors[int(std::lround(a / 45.0) + 8) % 8];
}

std::string TurnOf(double turn_deg, double min_deg) {
  return turn_deg > min_deg ? "left" : turn_deg < -min_deg ? "right" : "none";
}

}  // namespace

MotionFeatures Classify(const ExperimentDef& def, const Trajectory& run) {
  const Start start = StartOf(run);
  MotionFeatures f;
  bool fell = false;
  const Sample* lying = nullptr;
  const Sample* most_tilted = start.at;
  double most_tilt = 0.0;
  std::string last;
  for (const Sample& s : run.samples) {
    if (s.t_s < start.at->t_s) continue;
    if (s.posture != last) {
      f.postures += (f.postures.empty() ? "" : ">") + s.posture;
      last = s.posture;
    }
    if (s.posture == "balance" && !fell) f.stumbled = true;
    if (s.posture == "settle") fell = true;
    const Tilt t = TiltOf(s.q);
    const double pitch = t.pitch_rad / kDeg, roll = t.roll_rad / kDeg;
    f.max_pitch_deg = std::max(f.max_pitch_deg, std::abs(pitch));
    f.max_roll_deg = std::max(f.max_roll_deg, std::abs(roll));
    if (std::abs(pitch) + std::abs(roll) > most_tilt)
      most_tilt = std::abs(pitch) + std::abs(roll), most_tilted = &s;
    if (!lying && (std::abs(pitch) > def.lying_deg || std::abs(roll) > def.lying_deg)) {
      lying = &s;
      f.outcome = std::abs(pitch) <= def.lying_deg ? "fell-side"
                  : pitch > 0                      ? "fell-forward"
                                                   : "fell-backward";
    }
  }
  fell = fell || lying;
  if (!fell)
    f.outcome = f.stumbled ? "stumbled" : "stood";
  else if (!lying)
    f.outcome = "fell-side";  // settled leaning on a side, never lying on front or back
  const Sample& end = run.samples.back();
  const glm::dvec3 d = end.p_m - start.at->p_m;
  const double fwd = glm::dot(d, start.forward), lft = glm::dot(d, start.left);
  f.travel_m = std::hypot(fwd, lft);
  f.travel = f.travel_m < def.travel_min_m ? "in-place" : SectorOf(fwd, lft);
  // A fall goes where the head went as it lay down, and turns as far as it had turned by then;
  // a stumble goes where the feet ended up and turns as far as it stands turned at the end.
  const Sample& turned_at = lying ? *lying : end;
  f.turn_deg = WrapDeg(TiltOf(turned_at.q).yaw_rad / kDeg - start.yaw_deg);
  f.turn = TurnOf(f.turn_deg, def.turn_min_deg);
  if (fell) {  // lying down, or where it leant furthest when it settled leaning on a side
    const glm::dvec3 up = (lying ? lying : most_tilted)->q * glm::dvec3(0, 1, 0);
    f.direction = SectorOf(glm::dot(up, start.forward), glm::dot(up, start.left));
  } else {
    f.direction = f.travel;
  }
  f.rest_s = end.t_s - run.first_force_s;
  return f;
}

std::string PatternOf(const MotionFeatures& f) {
  const bool fell = f.outcome.starts_with("fell");
  const std::string kind = !fell        ? (f.stumbled ? "stumbles" : "sways")
                           : f.stumbled ? "stumbles, then falls"
                                        : "falls";
  std::string out = kind;
  if (f.direction != "in-place" || kind != "sways") out += " " + f.direction;
  if (f.turn != "none") out += ", turning " + f.turn;
  return out;
}

std::vector<double> ObserverFeatures(const Trajectory& run) {
  const Start start = StartOf(run);
  std::vector<double> out;
  size_t i = 0;
  for (double after : {0.1, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0}) {
    while (i + 1 < run.samples.size() && run.samples[i + 1].t_s <= start.at->t_s + after) ++i;
    const Sample& s = run.samples[i];
    const glm::dvec3 d = s.p_m - start.at->p_m;
    const Tilt t = TiltOf(s.q);
    out.insert(out.end(),
               {glm::dot(d, start.forward) * 100.0, glm::dot(d, start.left) * 100.0, t.pitch_rad,
                t.roll_rad, WrapDeg(t.yaw_rad / kDeg - start.yaw_deg) * kDeg});
  }
  return out;
}

}  // namespace kobito::runtime
