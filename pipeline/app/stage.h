#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "pipeline/core/progress.h"
#include "pipeline/db/database.h"
#include "pipeline/db/stage_run.h"
#include "pipeline/io/run_layout.h"

namespace semexp::app {

namespace fs = std::filesystem;

// Options every stage has (docs/architecture.md).
struct CommonOptions {
  std::string run_dir;            // --run: the run directory the stage reads and writes
  std::string config;             // --config: YAML file of stage options (command line wins)
  bool quiet = false;             // --quiet: no informational messages
  std::string progress = "auto";  // --progress: auto | always | never
  bool check_options = false;     // --check-options: check the options, then exit
};

// What a stage's work function gets: where to work, the run database, its own stage run (for
// artifacts), and how to report.
struct StageContext {
  fs::path run_dir;
  db::Database* db = nullptr;
  db::StageRun* run = nullptr;
  ProgressMode progress = ProgressMode::kAuto;
  bool quiet = false;

  // An informational line on stderr, prefixed with the stage name, unless --quiet.
  void Log(const std::string& line) const;
  std::string stage;
};

// The skeleton of every semexp-<stage> main: parse (CLI11 + --config YAML), check options (exit
// 2), open RUN/run.db, record the stage run (running → ok | failed), run, report errors as one
// line naming file and field (exit 1). Usage:
//   Stage stage("simulate", "Render a flight along given poses");
//   stage.cli().add_option("--world", opts.world, "...")->required();
//   return stage.Main(argc, argv, [&] { opts.Check(); }, [&](StageContext& ctx) { ... });
// Where a stage works: its directory option and the database in it (semexp-report works in
// reports/NAME with --out and records itself in report.db).
struct WorkDir {
  std::string flag = "--run";
  std::string help = "Run directory (created if missing)";
  std::string db_file = io::RunLayout::kDbFile;
};

class Stage {
 public:
  Stage(std::string name, std::string description, WorkDir dir = {});

  CLI::App& cli() { return app_; }
  const CommonOptions& common() const { return common_; }

  int Main(int argc, char** argv, const std::function<void()>& check,
           const std::function<void(StageContext&)>& run);

 private:
  std::string name_;
  WorkDir dir_;
  CLI::App app_;
  CommonOptions common_;
};

// Version string of this build of semexp.
std::string Version();

}  // namespace semexp::app
