#pragma once

// semexp-experiment's command: what to make of which experiment files, and where to write it.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/stages/experiment.h"

namespace CLI {
class App;
}

namespace semexp::stages {

// What semexp-experiment writes: make rules, the JSON job list, the run directories, or nothing
// (check: every stage command is run with --check-options).
enum class ExperimentOutput { kMake, kJson, kList, kCheck };
inline const std::vector<std::pair<std::string, ExperimentOutput>> kExperimentOutputNames = {
    {"make", ExperimentOutput::kMake},
    {"json", ExperimentOutput::kJson},
    {"list", ExperimentOutput::kList},
    {"check", ExperimentOutput::kCheck}};

struct ExperimentCommand {
  ExperimentOutput output = ExperimentOutput::kMake;
  std::vector<std::string> files;  // experiment files (YAML)
  std::string seeds;               // "N" (seeds 1..N) or "1,4,7"; empty = each file's seeds
  ExperimentOptions experiment;
  GenerateOptions generate;
  std::filesystem::path out;  // written atomically; empty = standard output
};

// The command line of semexp-experiment into `command`.
void AddExperimentCommand(CLI::App& cli, ExperimentCommand& command);

// Loads the files and writes what `command` asks for; `check` reports the number of commands it
// checked on standard error. Throws Error (UsageError for bad --seeds).
void RunExperimentCommand(const ExperimentCommand& command);

}  // namespace semexp::stages
