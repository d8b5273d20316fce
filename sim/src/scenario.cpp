#include "kobito/sim/scenario.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include "kobito/config/tilt.hpp"

namespace kobito::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Uniform in [-1, 1) from a 64-bit Mersenne Twister: the same on every platform, unlike
// std::uniform_real_distribution.
double Symmetric(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-52 - 1.0; }

// Fills in the kobitos and cans of a crowd: a square grid, every (k+1)-th cell a can.
void ExpandCrowd(const CrowdDef& crowd, int count, WorldDef& world, ScenarioDef& s) {
  const int cans = std::max(1, count / crowd.kobitos_per_can);
  const int cells = count + cans;
  const int side = int(std::ceil(std::sqrt(double(cells))));
  const double extent = side * crowd.spacing_m;
  world.table_size_m.x = world.table_size_m.z = extent + 0.3;
  std::mt19937_64 rng(0x6b6f6269746fULL);  // fixed: a crowd is the same on every run
  int placed_cans = 0, placed_kobitos = 0;
  for (int i = 0; i < cells; ++i) {
    const glm::dvec3 p((i % side + 0.5) * crowd.spacing_m - extent / 2, 0.0,
                       (i / side + 0.5) * crowd.spacing_m - extent / 2);
    const bool can_here =
        placed_cans < cans && i % (crowd.kobitos_per_can + 1) == crowd.kobitos_per_can;
    if (can_here || placed_kobitos == count) {
      s.cans.push_back(
          {.mode = CanMode::kDynamic, .p_m = p + glm::dvec3(0.0, 0.04, 0.0), .waypoints = {}});
      ++placed_cans;
    } else {
      s.kobitos.push_back(
          {.p_m = p, .yaw_deg = 180.0 * Symmetric(rng), .behaviour = Behaviour::kSeekCan});
      ++placed_kobitos;
    }
  }
}

}  // namespace

glm::dvec3 CanPositionAt(const CanSpawnDef& can, double t_s) {
  const auto& w = can.waypoints;
  if (w.empty()) return can.p_m;
  if (t_s <= w.front().t_s) return w.front().p_m;
  for (size_t i = 1; i < w.size(); ++i) {
    if (t_s <= w[i].t_s) {
      const double f = (t_s - w[i - 1].t_s) / (w[i].t_s - w[i - 1].t_s);
      return glm::mix(w[i - 1].p_m, w[i].p_m, f);
    }
  }
  return w.back().p_m;
}

Result<ScenarioRun> ScenarioRun::Create(const WorldDef& world_def, const CharacterDef& character,
                                        const ScenarioSet& set, const ScenarioDef& scenario,
                                        const ScenarioOptions& options) {
  WorldDef wd = world_def;
  ScenarioDef s = scenario;
  if (s.crowd) ExpandCrowd(*s.crowd, options.count > 0 ? options.count : s.crowd->count, wd, s);
  auto world = World::Create(wd, character);
  if (!world) return std::unexpected(world.error());
  std::mt19937_64 rng(options.seed);
  const double jitter_m = options.seed ? set.jitter_mm / 1000.0 : 0.0;
  const double jitter_rad = options.seed ? set.jitter_deg * kDeg : 0.0;
  for (const KobitoSpawnDef& k : s.kobitos) {
    const Tilt t{.pitch_rad = k.pitch_deg * kDeg + jitter_rad * Symmetric(rng),
                 .roll_rad = k.roll_deg * kDeg + jitter_rad * Symmetric(rng),
                 .yaw_rad = k.yaw_deg * kDeg + jitter_rad * Symmetric(rng)};
    glm::dvec3 p = k.p_m;
    p.x += jitter_m * Symmetric(rng);
    p.z += jitter_m * Symmetric(rng);
    world->AddKobito({p, FromTilt(t)}, k.behaviour);
  }
  for (const CanSpawnDef& c : s.cans) world->AddCan({CanPositionAt(c, 0.0), {1, 0, 0, 0}}, c.mode);
  return ScenarioRun(std::move(*world), std::move(s));
}

void ScenarioRun::Tick() {
  const double t_end = world_.time_s() + world_.def().tick_s();
  for (int i = 0; i < world_.can_count(); ++i) {
    const CanSpawnDef& c = scenario_.cans[i];
    if (c.mode == CanMode::kKinematic)
      world_.SetCanTarget(i, {CanPositionAt(c, t_end), {1, 0, 0, 0}});
  }
  world_.Tick();
}

}  // namespace kobito::sim
