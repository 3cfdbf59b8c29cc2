// semexp-experiment: an experiment file → make rules, a JSON job list or the list of its runs.
#include <CLI/CLI.hpp>

#include <iostream>

#include "pipeline/app/stage.h"
#include "pipeline/core/error.h"
#include "pipeline/stages/experiment_command.h"

int main(int argc, char** argv) {
  using namespace semexp;
  stages::ExperimentCommand command;
  CLI::App cli(
      "Turn experiment files (pipeline/experiments/*.yaml, schemas/experiment.md) into make rules "
      "(`make`), a JSON job list for a workflow engine (`json`) or their run directories (`list`); "
      "`check` runs every stage command with --check-options, so a bad option fails before any "
      "run.",
      "semexp-experiment");
  cli.option_defaults()->always_capture_default();
  cli.set_version_flag("--version", "semexp " + app::Version());
  stages::AddExperimentCommand(cli, command);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cli.exit(e);
    std::cerr << "semexp-experiment: usage: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    stages::RunExperimentCommand(command);
    return 0;
  } catch (const Error& e) {
    std::cerr << "semexp-experiment: " << (e.code() == ExitCode::kUsage ? "usage: " : "error: ")
              << e.what() << "\n";
    return static_cast<int>(e.code());
  }
}
