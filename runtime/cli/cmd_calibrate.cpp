// `kobito calibrate`: the group of calibration subcommands a technician runs on site
// (docs/calibration.md). Each calibration adds its own subcommand here.
#include "commands.hpp"

namespace kobito::runtime {

void AddCalibrateCommand(CLI::App& app, int& exit_code) {
  CLI::App* calibrate = app.add_subcommand("calibrate", "calibrate the installation on site");
  calibrate->require_subcommand(1);
  AddCalibrateCameraCommand(*calibrate, exit_code);
  AddCalibrateLayoutCommand(*calibrate, exit_code);
  AddCalibrateCheckCommand(*calibrate, exit_code);
  AddCalibrateActuatorCommand(*calibrate, exit_code);
  AddCalibrateDisplayCommand(*calibrate, exit_code);
}

}  // namespace kobito::runtime
