#include "pipeline/stages/experiment_command.h"

#include <CLI/CLI.hpp>

#include <iostream>

#include "pipeline/app/cli.h"
#include "pipeline/core/fs.h"

namespace semexp::stages {

void AddExperimentCommand(CLI::App& cli, ExperimentCommand& c) {
  app::AddChoice(cli, "format", c.output, kExperimentOutputNames, "make | json | list | check")
      ->required()
      ->default_str("");  // required: no default to show
  cli.add_option("experiments", c.files, "Experiment files (YAML)")->required();
  cli.add_option("--seeds", c.seeds, "N (seeds 1..N) or a list 1,4,7 (default: each file's seeds)");
  cli.add_option("--runs-root", c.experiment.runs_root,
                 "Run directories go below ROOT/EXPERIMENT/CONFIG/");
  cli.add_option("--bin", c.generate.bin, "Directory of the semexp-* executables");
  cli.add_option("--report", c.generate.report,
                 "Report directory over all runs (empty = no report rule)");
  cli.add_option("--out", c.out, "Output file (written atomically; default stdout)");
}

void RunExperimentCommand(const ExperimentCommand& c) {
  ExperimentOptions options = c.experiment;
  if (!c.seeds.empty()) options.seeds = ParseSeeds(c.seeds);
  std::vector<Experiment> experiments;
  for (const std::string& f : c.files) experiments.push_back(LoadExperiment(f, options));
  std::string text;
  switch (c.output) {
    case ExperimentOutput::kMake:
      text = GenerateMake(experiments, c.generate);
      break;
    case ExperimentOutput::kJson:
      text = GenerateJson(experiments, c.generate);
      break;
    case ExperimentOutput::kCheck: {
      const size_t checked = CheckCommands(experiments, c.generate);  // throws before any output
      std::cerr << "semexp-experiment: " << checked << " stage commands checked\n";
      break;
    }
    case ExperimentOutput::kList:
      for (const Experiment& ex : experiments) {
        for (const ExperimentRun& run : ex.runs) text += run.dir.string() + "\n";
      }
      break;
  }
  if (c.out.empty()) {
    std::cout << text;
  } else {
    WriteFileAtomic(c.out, text);
  }
}

}  // namespace semexp::stages
