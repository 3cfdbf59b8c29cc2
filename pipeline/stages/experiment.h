#pragma once

// An experiment (schemas/experiment.md): a list of runs and their stage options, as data. make
// rules, a JSON job list for a workflow engine, or a shell script are generated from it, so
// every scheduler runs the same commands.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace semexp::stages {

// One stage of one run: its executable name and arguments (after the executable).
struct StageCommand {
  std::string stage;              // explore, segment, ...
  std::vector<std::string> args;  // e.g. {"--run", "runs/paper/svoi/seed_1", "--seed", "1"}
};

struct ExperimentRun {
  std::string configuration;  // configuration name ([A-Za-z0-9_-]+)
  int seed = 1;
  std::filesystem::path dir;  // RUNS_ROOT/EXPERIMENT/CONFIGURATION/seed_SEED
  std::vector<StageCommand> stages;
};

struct Experiment {
  std::filesystem::path file;   // the experiment file it was read from
  std::string name;             // experiment name ([A-Za-z0-9_-]+)
  std::filesystem::path world;  // the world file (relative paths resolve from the working dir)
  std::vector<int> seeds;
  std::vector<ExperimentRun> runs;  // configurations × seeds, in file order
  std::vector<std::string> report_args;  // the file's `report` options, as semexp-report flags
};

// How runs are laid out and which seeds run (overrides of the file's own list).
struct ExperimentOptions {
  std::filesystem::path runs_root = "runs";  // run directories go below ROOT/EXPERIMENT/
  std::vector<int> seeds;                    // empty = the file's seeds
};

// Reads an experiment file (format semexp-experiment/1). Throws Error naming the file and the
// field (e.g. configurations[2].explore.utility) for anything malformed; unknown stage names and
// keys are errors, so a typo never silently runs the defaults.
Experiment LoadExperiment(const std::filesystem::path& file, const ExperimentOptions& options);

// Parses a --seeds value: "N" = 1..N, or a comma-separated list "1,4,7". Throws UsageError.
std::vector<int> ParseSeeds(const std::string& text);

// Generators. `bin` is the directory holding the semexp-* executables; `report` the report
// directory over all runs of `experiments` (empty = no report rule).
struct GenerateOptions {
  std::filesystem::path bin = "build/bin";
  std::filesystem::path report;  // e.g. reports/paper
};

// A makefile: target `all` (every run's stages, then the report), one stamp per run and stage
// (RUN/.make/STAGE.ok) depending on the previous stage, the executable and RUN/.make/STAGE.cmd
// (rewritten only when the command changes, so a changed option reruns that stage and what
// follows, and nothing else). Writes the .cmd files.
std::string GenerateMake(const std::vector<Experiment>& experiments,
                         const GenerateOptions& options);
// The job list of schemas/experiment.md ("semexp-jobs/2"): per run its stages' commands, stamps
// and intermediates, and the report command.
std::string GenerateJson(const std::vector<Experiment>& experiments,
                         const GenerateOptions& options);

// Runs each distinct stage command (first seed: seeds change no option; commands that differ
// only in the run directory once) and the report command with --check-options, so each stage
// parses and checks its options as a run would, reading and writing nothing. Throws Error naming
// the experiment file, the stage and the configuration, with the stage's own message, at the
// first command refused; returns how many commands ran.
size_t CheckCommands(const std::vector<Experiment>& experiments, const GenerateOptions& options);

// The command line of one stage, shell-quoted.
std::string CommandLine(const std::filesystem::path& bin, const StageCommand& command);

// The report command over all runs of `experiments`.
StageCommand ReportCommand(const std::vector<Experiment>& experiments,
                           const std::filesystem::path& report);

}  // namespace semexp::stages
