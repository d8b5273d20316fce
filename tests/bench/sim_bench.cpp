// Simulation + AI cost per 60 Hz tick for 1 to 1000 Kobitos, against the ragdoll baseline in the
// same world, measured in one run. After the benchmarks it prints how many of each fit a
// 16.7 ms tick on this core and their ratio (the goal: 1000 Kobitos; at least 10x as many
// Kobitos as ragdolls).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/kobito_def.hpp"
#include "kobito/config/scenarios_def.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/sim/ragdoll_baseline.hpp"
#include "kobito/sim/scenario.hpp"

namespace {

struct Data {
  kobito::WorldDef world;
  kobito::CharacterDef character;
  kobito::ScenarioSet scenarios;
};

const Data& Defaults() {
  static const Data d{*kobito::LoadWorldDef(kobito::DefaultDataDir() / "world.toml"),
                      *kobito::LoadCharacterDef(kobito::DefaultDataDir() / "kobito.toml"),
                      *kobito::LoadScenarioSet(kobito::DefaultDataDir() / "scenarios.toml")};
  return d;
}

std::map<std::string, std::map<int, double>> g_ms_per_tick;  // kind -> count -> ms

constexpr int kWarmupTicks = 60;  // the crowd starts to walk and settles its contacts

void BM_KobitoTick(benchmark::State& state) {
  const Data& d = Defaults();
  const int n = int(state.range(0));
  auto run = kobito::sim::ScenarioRun::Create(d.world, d.character, d.scenarios,
                                              **d.scenarios.Find("crowd"), {.count = n});
  for (int i = 0; i < kWarmupTicks; ++i) run->Tick();
  for (auto _ : state) run->Tick();
  state.counters["kobitos"] = n;
}

void BM_RagdollTick(benchmark::State& state) {
  const Data& d = Defaults();
  const int n = int(state.range(0));
  kobito::sim::RagdollBaseline ragdolls(d.world, d.character.gravity_m_s2, n,
                                        d.scenarios.Find("crowd").value()->crowd->spacing_m);
  for (int i = 0; i < kWarmupTicks; ++i) ragdolls.Tick();
  for (auto _ : state) ragdolls.Tick();
  state.counters["ragdolls"] = n;
  state.counters["bodies"] = ragdolls.body_count();
}

// A crowd changes as it runs (Kobitos gather at the cans), so every run measures the same ticks:
// a fixed count after the same warm-up, not as many as fit a time.
constexpr int kMeasuredTicks = 240;
BENCHMARK(BM_KobitoTick)
    ->Arg(1)
    ->Arg(10)
    ->Arg(100)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(kMeasuredTicks);
BENCHMARK(BM_RagdollTick)
    ->Arg(1)
    ->Arg(10)
    ->Arg(100)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(kMeasuredTicks);

// Collects each run's real time per iteration (one tick) for the ratio printed at the end.
class Collector : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      const std::string name = r.benchmark_name();
      const std::string kind = name.substr(0, name.find('/'));
      const int n = std::stoi(name.substr(name.find('/') + 1));
      g_ms_per_tick[kind][n] = r.GetAdjustedRealTime();  // in the benchmark's unit: ms
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  Collector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  auto& k = g_ms_per_tick["BM_KobitoTick"];
  auto& r = g_ms_per_tick["BM_RagdollTick"];
  if (k.count(100) && r.count(100)) {
    const double budget_ms = 1000.0 / Defaults().world.tick_hz;
    const double per_kobito = k[100] / 100, per_ragdoll = r[100] / 100;
    std::printf("\nper character per tick at 100: Kobito %.4f ms, ragdoll %.4f ms\n", per_kobito,
                per_ragdoll);
    std::printf("fit a %.1f ms tick (linear from 100): %.0f Kobitos, %.0f ragdolls: ratio %.1fx\n",
                budget_ms, budget_ms / per_kobito, budget_ms / per_ragdoll,
                per_ragdoll / per_kobito);
    if (k.count(1000))
      std::printf("1000 Kobitos measured: %.2f ms per tick (budget %.1f ms)\n", k[1000], budget_ms);
  }
  benchmark::Shutdown();
  return 0;
}
