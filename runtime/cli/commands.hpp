// The `kobito` program's subcommands. Each Add*Command registers one subcommand on `app`; its
// callback stores the process exit code in `exit_code`.
#pragma once

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "kobito/config/data_dir.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/runtime/installation_loop.hpp"
#include "kobito/runtime/stop_signals.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::runtime {

// Exit codes that mean something to a script calling `kobito`.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // the job ran and failed (e.g. a device vanished)
inline constexpr int kExitBadInput = 2;  // bad arguments, data files or config: nothing was run

// Prints why `run`'s or `demo`'s set-up failed ("kobito run: ...") and returns the exit code for
// it.
inline int ReportSetupFailure(std::string_view command, const SetupFailure& failure) {
  if (failure.kind == SetupFailure::kStopped) return ReportStopped(command, failure.error.what);
  fmt::print(stderr, "{}: {}\n", command, failure.error.message());
  return failure.kind == SetupFailure::kWindow ? kExitFailure : kExitBadInput;
}

void AddSimCommand(CLI::App& app, int& exit_code);
void AddDemoCommand(CLI::App& app, int& exit_code);
void AddRunCommand(CLI::App& app, int& exit_code);
void AddReplayCommand(CLI::App& app, int& exit_code);
void AddKeyframesCommand(CLI::App& app, int& exit_code);
void AddTrackCommand(CLI::App& app, int& exit_code);
void AddTagsCommand(CLI::App& app, int& exit_code);
void AddExperimentCommand(CLI::App& app, int& exit_code);

// `kobito calibrate`: the group (cmd_calibrate.cpp), and one function per calibration that adds
// its subcommand to the group (cmd_calibrate_<name>.cpp).
void AddCalibrateCommand(CLI::App& app, int& exit_code);
void AddCalibrateCameraCommand(CLI::App& calibrate, int& exit_code);
void AddCalibrateLayoutCommand(CLI::App& calibrate, int& exit_code);
void AddCalibrateCheckCommand(CLI::App& calibrate, int& exit_code);
void AddCalibrateActuatorCommand(CLI::App& calibrate, int& exit_code);
void AddCalibrateDisplayCommand(CLI::App& calibrate, int& exit_code);

// --seconds of sim, demo and run: a finite duration > 0 of at most a week (NaN, infinity and 1e300
// are refused at the option, exit 2).
inline constexpr double kMaxRunSeconds = 7 * 24 * 3600.0;
inline CLI::Validator RunSeconds() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double s = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0' || !std::isfinite(s) || s <= 0 ||
            s > kMaxRunSeconds)
          return fmt::format("{} is not a duration in seconds > 0 and at most {} (a week)", text,
                             kMaxRunSeconds);
        return {};
      },
      "SECONDS (0, 604800]");
}

// --seed of sim, experiment and demo forces: a whole number in [0, 2^63), so every JSON reader
// takes the state log's "seed" as the integer it is (-1, 2^63 and 1.5 are refused at the option,
// exit 2).
inline CLI::Validator SeedRange() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.size() <= 19 &&
                            std::ranges::all_of(text, [](char c) { return c >= '0' && c <= '9'; });
        if (!digits || std::strtoull(text.c_str(), nullptr, 10) >> 63)
          return fmt::format(
              "{} is not a seed: a whole number from 0 to 9223372036854775807 "
              "(2^63 - 1)",
              text);
        return {};
      },
      "SEED [0, 2^63)");
}

// The whole ticks or frames at `rate_hz` in `seconds`, at least one: a run shorter than a tick
// still runs one.
inline std::int64_t StepsIn(double seconds, double rate_hz) {
  return std::max<std::int64_t>(1, std::llround(seconds * rate_hz));
}

// --config FILE of demo, run and replay: the installation config (docs/installation.md).
inline void AddConfigOption(CLI::App& cmd, std::string& config) {
  cmd.add_option("--config", config,
                 "Installation config (default: the embedded config/default/installation.toml)");
}

// --force of every command that writes files (README "Commands"): without it an existing output
// is refused before any work (CheckOutputFiles); with it, it is replaced atomically.
inline void AddForceOption(CLI::App& cmd, bool& force) {
  cmd.add_flag("--force", force,
               "Replace existing output files (each is written beside it as .partial, then renamed "
               "over it; a tag track when its first frame is recorded); without --force an "
               "existing output is refused");
}

// What the commands that track without an installation (track, calibrate layout) load: the data
// folder's world and a tracking config (`config`; empty: the data folder's tracking/tracking.toml).
struct TrackingConfig {
  std::filesystem::path file;
  WorldDef world;
  tracking::TrackingConfig def;
};
inline std::filesystem::path TrackingConfigFile(const std::string& config) {
  return config.empty() ? DefaultTrackingFile() : std::filesystem::path(config);
}
inline Result<TrackingConfig> LoadTrackingConfig(const std::string& config) {
  auto world = LoadWorldDef(DefaultDataDir() / "world.toml");
  if (!world) return std::unexpected(world.error());
  TrackingConfig out{TrackingConfigFile(config), std::move(*world), {}};
  auto def = tracking::LoadTrackingConfig(out.file, out.world.can_size_m);
  if (!def) return std::unexpected(def.error());
  out.def = std::move(*def);
  return out;
}

// The synthetic scene `--source synthetic` renders: synthetic.toml beside the tracking config, or,
// when that folder has none (a user's small tracking.toml), the data folder's.
inline std::filesystem::path SyntheticSceneFile(const std::filesystem::path& tracking_toml) {
  const std::filesystem::path beside = tracking_toml.parent_path() / "synthetic.toml";
  std::error_code ec;
  return std::filesystem::exists(beside, ec) ? beside
                                             : DefaultDataDir() / "tracking" / "synthetic.toml";
}

}  // namespace kobito::runtime
