// `kobito sim`: a headless scenario run that writes the state log and prints a summary. Ctrl-C or
// SIGTERM ends it after the tick being run: the state log is finished there (stop_signals.hpp).
#include <fmt/format.h>

#include <chrono>
#include <cstdio>

#include "commands.hpp"
#include "kobito/animation/animator.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/config/durable_file.hpp"
#include "kobito/config/kobito_def.hpp"
#include "kobito/config/scenarios_def.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/runtime/kobito_poses.hpp"
#include "kobito/runtime/output_rule.hpp"
#include "kobito/runtime/sim_data.hpp"
#include "kobito/runtime/sim_stats.hpp"
#include "kobito/runtime/state_log.hpp"
#include "kobito/runtime/stop_signals.hpp"
#include "kobito/sim/scenario.hpp"

namespace kobito::runtime {
namespace {

struct SimArgs {
  std::string scenario;
  double seconds = 0.0;  // 0: the scenario's own length
  std::string out;
  int count = 0;
  std::uint64_t seed = 0;
  std::string data_dir;
  bool force = false;  // replace an existing state log
};

int RunSim(const SimArgs& args) {
  const OutputFile outputs[] = {{"--out", args.out}};
  if (auto ok = CheckOutputFiles(outputs, args.force); !ok) {
    fmt::print(stderr, "kobito sim: {}\n", ok.error().message());
    return kExitBadInput;
  }
  const StopSignals stop;
  auto data =
      LoadSimData(args.data_dir.empty() ? DefaultDataDir() : std::filesystem::path(args.data_dir));
  if (!data) {
    fmt::print(stderr, "kobito sim: {}\n", data.error().message());
    return kExitBadInput;
  }
  const WorldDef* world_def = &data->world;
  const ScenarioSet* scenarios = &data->scenarios;
  auto scenario = scenarios->Find(args.scenario);
  if (!scenario) {
    fmt::print(stderr, "kobito sim: {}\n", scenario.error().message());
    return kExitBadInput;
  }
  if (args.count > 0 && !(*scenario)->crowd) {
    fmt::print(stderr,
               "kobito sim: --count: scenario {} is not a crowd: its Kobitos are listed in "
               "scenarios.toml (--count is for crowd scenarios)\n",
               args.scenario);
    return kExitBadInput;
  }
  auto run = sim::ScenarioRun::Create(*world_def, data->character, *scenarios, **scenario,
                                      {.count = args.count, .seed = args.seed});
  if (!run) {
    fmt::print(stderr, "kobito sim: {}\n", run.error().message());
    return kExitBadInput;
  }
  if (StopRequested()) return ReportStopped("kobito sim", "nothing written");
  auto file = PartialFile::Create(args.out, "the state log");
  if (!file) {
    fmt::print(stderr, "kobito sim: {}\n", file.error().message());
    return kExitBadInput;
  }
  std::ostream& log = file->stream();
  const double seconds = args.seconds > 0 ? args.seconds : (*scenario)->seconds;
  const std::int64_t ticks = StepsIn(seconds, world_def->tick_hz);
  auto header = StateLogHeader(args.scenario, run->world(), args.seed);
  if (!header) {
    fmt::print(stderr, "kobito sim: {}\n", header.error().message());
    return kExitBadInput;
  }
  log << *header << '\n';
  SimStats stats;
  KobitoPoses poses(data->animation);
  const auto start = std::chrono::steady_clock::now();
  // A write that failed (a full disk) ends the run: the commit says why.
  for (std::int64_t i = 0; i < ticks && !StopRequested() && log; ++i) {
    run->Tick();
    poses.Update(run->world());
    stats.Observe(run->world());
    auto line = StateLogLine(run->world(), poses);
    if (!line) {
      fmt::print(stderr, "kobito sim: {}\n", line.error().message());
      return kExitFailure;
    }
    log << *line << '\n';
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (auto committed = file->Commit(); !committed) {
    fmt::print(stderr, "kobito sim: {}\n", committed.error().message());
    return kExitFailure;
  }

  const sim::World& w = run->world();
  fmt::print("scenario {} ({}): {:.1f} s simulated, {} ticks of {} steps, {} Kobitos, {} cans\n",
             args.scenario, (*scenario)->description, w.time_s(), w.tick(), world_def->substeps,
             w.kobito_count(), w.can_count());
  fmt::print("wall time {:.2f} s, {:.2f}x real time, {:.3f} ms per tick\n", wall_s,
             w.time_s() / std::max(wall_s, 1e-9),
             1e3 * wall_s / double(std::max<std::int64_t>(w.tick(), 1)));
  const int shown = std::min(w.kobito_count(), 10);
  for (int i = 0; i < shown; ++i) {
    const KobitoStats& s = stats.kobitos()[size_t(i)];
    const sim::KobitoView& k = w.kobito(i);
    fmt::print(
        "  kobito {}: walked {:.3f} m, falls {}, stand-ups {}, pushes {}, max pitch {:.0f} deg, "
        "max roll {:.0f} deg, now {} / {}\n",
        i, s.distance_m, s.falls, s.standups, s.pushes, s.max_abs_pitch_deg, s.max_abs_roll_deg,
        sim::Name(k.ai.posture), ActionName(k.ai.action));
  }
  if (w.kobito_count() > shown) fmt::print("  ... and {} more\n", w.kobito_count() - shown);
  if (w.can_count() > 0) fmt::print("  can 0 travelled {:.3f} m\n", stats.can_travel_m());
  if (w.resets().kobitos + w.resets().cans > 0)
    fmt::print("  resets after numerical blow-ups or falls off the table: {} Kobitos, {} cans\n",
               w.resets().kobitos, w.resets().cans);
  fmt::print("state log: {}\n", args.out);
  if (StopRequested())
    return ReportStopped("kobito sim", fmt::format("the state log {} ends after tick {} of {}",
                                                   args.out, w.tick(), ticks));
  return kExitOk;
}

}  // namespace

void AddSimCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SimArgs>();
  CLI::App* cmd =
      app.add_subcommand("sim", "Run a simulation scenario headless; write its state log");
  cmd->add_option("--scenario", args->scenario,
                  "Scenario name from scenarios.toml (push, trio, crowd, ...)")
      ->required();
  cmd->add_option("--seconds", args->seconds, "Simulated seconds (default: the scenario's)")
      ->check(RunSeconds());
  cmd->add_option("--out", args->out, "State log to write (JSON Lines)")->required();
  cmd->add_option("--count", args->count, "Number of Kobitos in a crowd scenario")
      ->check(CLI::Range(1, 100000));  // as scenarios.toml's crowd.count
  cmd->add_option("--seed", args->seed, "Jitter the spawns with this seed (0: exactly as written)")
      ->check(SeedRange());
  cmd->add_option("--data", args->data_dir, "Data folder (default: config/default)");
  AddForceOption(*cmd, args->force);
  cmd->callback([args, &exit_code] { exit_code = RunSim(*args); });
}

}  // namespace kobito::runtime
