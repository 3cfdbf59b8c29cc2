// semexp-experiment: an experiment file → make rules, a JSON job list or the list of its runs.
#include <CLI/CLI.hpp>

#include <iostream>

#include "pipeline/stages/experiment.h"
#include "pipeline/app/stage.h"
#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"

int main(int argc, char** argv) {
  using namespace semexp;
  std::string format;
  std::vector<std::string> files;
  std::string seeds;
  std::string out;
  semexp::stages::ExperimentOptions options;
  semexp::stages::GenerateOptions generate;
  std::string runs_root = options.runs_root.string();
  std::string bin = generate.bin.string();
  std::string report;

  CLI::App cli(
      "Turn experiment files (pipeline/experiments/*.yaml, schemas/experiment.md) into make rules "
      "(`make`), a JSON job list for a workflow engine (`json`) or their run directories (`list`); "
      "`check` runs every stage command with --check-options, so a bad option fails before any "
      "run.",
      "semexp-experiment");
  cli.option_defaults()->always_capture_default();
  cli.set_version_flag("--version", "semexp " + app::Version());
  cli.add_option("format", format, "make | json | list | check")
      ->required()
      ->check(CLI::IsMember({"make", "json", "list", "check"}));
  cli.add_option("experiments", files, "Experiment files (YAML)")->required();
  cli.add_option("--seeds", seeds, "N (seeds 1..N) or a list 1,4,7 (default: each file's seeds)");
  cli.add_option("--runs-root", runs_root, "Run directories go below ROOT/EXPERIMENT/CONFIG/");
  cli.add_option("--bin", bin, "Directory of the semexp-* executables");
  cli.add_option("--report", report, "Report directory over all runs (empty = no report rule)");
  cli.add_option("--out", out, "Output file (written atomically; default stdout)");
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cli.exit(e);
    std::cerr << "semexp-experiment: usage: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    if (!seeds.empty()) options.seeds = semexp::stages::ParseSeeds(seeds);
    options.runs_root = runs_root;
    generate.bin = bin;
    generate.report = report;
    std::vector<semexp::stages::Experiment> experiments;
    for (const std::string& f : files) experiments.push_back(semexp::stages::LoadExperiment(f, options));
    std::string text;
    if (format == "make") {
      text = semexp::stages::GenerateMake(experiments, generate);
    } else if (format == "json") {
      text = semexp::stages::GenerateJson(experiments, generate);
    } else if (format == "check") {
      const size_t n = semexp::stages::CheckCommands(experiments, generate);
      std::cerr << "semexp-experiment: " << n << " stage commands checked\n";
    } else {
      for (const auto& ex : experiments) {
        for (const auto& run : ex.runs) text += run.dir.string() + "\n";
      }
    }
    if (out.empty()) {
      std::cout << text;
    } else {
      WriteFileAtomic(out, text);
    }
    return 0;
  } catch (const Error& e) {
    std::cerr << "semexp-experiment: " << (e.code() == ExitCode::kUsage ? "usage: " : "error: ")
              << e.what() << "\n";
    return static_cast<int>(e.code());
  }
}
