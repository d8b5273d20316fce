// The `kobito` program's subcommands. Each Add*Command registers one subcommand on `app`; its
// callback stores the process exit code in `exit_code`.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace kobito::runtime {

// Exit codes that mean something to a script calling `kobito`.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // the job ran and failed (e.g. a device vanished)
inline constexpr int kExitBadInput = 2;  // bad arguments, data files or config: nothing was run

void AddSimCommand(CLI::App& app, int& exit_code);
void AddDemoCommand(CLI::App& app, int& exit_code);
void AddRunCommand(CLI::App& app, int& exit_code);
void AddReplayCommand(CLI::App& app, int& exit_code);
void AddKeyframesCommand(CLI::App& app, int& exit_code);
void AddTrackCommand(CLI::App& app, int& exit_code);
void AddTagsCommand(CLI::App& app, int& exit_code);

// `kobito calibrate`: the group (cmd_calibrate.cpp), and one function per calibration that adds
// its subcommand to the group (cmd_calibrate_<name>.cpp).
void AddCalibrateCommand(CLI::App& app, int& exit_code);
void AddCalibrateCameraCommand(CLI::App& calibrate, int& exit_code);
void AddCalibrateLayoutCommand(CLI::App& calibrate, int& exit_code);
void AddCalibrateCheckCommand(CLI::App& calibrate, int& exit_code);
void AddCalibrateActuatorCommand(CLI::App& calibrate, int& exit_code);
void AddCalibrateDisplayCommand(CLI::App& calibrate, int& exit_code);

// --config FILE of demo, run and replay: the installation config (docs/installation.md).
inline void AddConfigOption(CLI::App& cmd, std::string& config) {
  cmd.add_option("--config", config,
                 "Installation config (default: the embedded config/default/installation.toml)");
}

}  // namespace kobito::runtime
