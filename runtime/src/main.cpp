// kobito: the runtime of the Kobito installation. `kobito --help` lists the subcommands.
#include <CLI/CLI.hpp>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"kobito: the runtime of the Kobito installation"};
  app.require_subcommand(1);
  int exit_code = kobito::runtime::kExitOk;
  kobito::runtime::AddDemoCommand(app, exit_code);
  kobito::runtime::AddRunCommand(app, exit_code);
  kobito::runtime::AddReplayCommand(app, exit_code);
  kobito::runtime::AddSimCommand(app, exit_code);
  kobito::runtime::AddKeyframesCommand(app, exit_code);
  kobito::runtime::AddTrackCommand(app, exit_code);
  kobito::runtime::AddTagsCommand(app, exit_code);
  kobito::runtime::AddExperimentCommand(app, exit_code);
  kobito::runtime::AddCalibrateCommand(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : kobito::runtime::kExitBadInput;
  }
  return exit_code;
}
