// kobito: the runtime of the Kobito installation. `kobito --help` lists the subcommands.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "commands.hpp"

namespace {

// "kobito calibrate display": the program and the chain of subcommands the user ran.
std::string CommandName(const CLI::App& app) {
  std::string name = "kobito";
  for (const CLI::App* cmd = &app; !cmd->get_subcommands().empty();) {
    cmd = cmd->get_subcommands().front();
    name += " " + cmd->get_name();
  }
  return name;
}

}  // namespace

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
  } catch (const std::exception& e) {
    // A command's own failures are Errors; whatever is thrown still ends the job with a message
    // naming the command, not an abort.
    fmt::print(stderr, "{}: failed: {}\n", CommandName(app), e.what());
    return kobito::runtime::kExitFailure;
  }
  return exit_code;
}
