#include "pipeline/app/stage.h"

#include <malloc.h>

#include <cstdio>
#include <iostream>

#include "pipeline/app/cli.h"
#include "pipeline/app/termination.h"
#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"

namespace semexp::app {

std::string Version() { return SEMEXP_VERSION; }

namespace {

// An error found while writing under a staging name (RUN/.map.tmp-123/map.ot, see StagingName)
// names the output the user knows (RUN/map/map.ot): the staged one is gone.
Error NamingPublishedFile(const Error& e) {
  const std::string file = PublishedPath(e.file());
  return file == e.file() ? e : Error(file, e.field(), e.message(), e.code());
}

}  // namespace

void StageContext::Log(const std::string& line) const {
  if (!quiet) std::cerr << "semexp-" << stage << ": " << line << "\n";
}

Stage::Stage(std::string name, std::string description, WorkDir dir)
    : name_(std::move(name)),
      dir_(std::move(dir)),
      app_(std::move(description), "semexp-" + name_) {
  // Stages allocate and free frame-sized buffers (7 MB of points, images) every frame. glibc
  // would map each from the kernel afresh and hand it back on free, page-faulting and zeroing it
  // every frame (16 % of semexp-segment's CPU); keep them on the heap instead.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  // --help shows every option with its default (docs/architecture.md).
  app_.option_defaults()->always_capture_default();
  app_.config_formatter(MakeYamlConfig());
  app_.allow_config_extras(CLI::config_extras_mode::error);
  app_.set_config("--config", "", "YAML file of stage options (command line wins)");
  app_.set_version_flag("--version", "semexp " + Version());
  app_.add_option(dir_.flag, common_.run_dir, dir_.help)->required();
  app_.add_flag("--quiet", common_.quiet, "No informational messages");
  app_.add_option("--progress", common_.progress, "Progress bar on stderr: auto|always|never")
      ->check(CLI::IsMember({"auto", "always", "never"}));
  app_.add_flag("--check-options", common_.check_options,
                "Parse and check the options as a run would, then exit 0 (nothing is read from "
                "or written to the run directory)");
}

int Stage::Main(int argc, char** argv, const std::function<void()>& check,
                const std::function<void(StageContext&)>& run) {
  const std::string prog = "semexp-" + name_;
  try {
    app_.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app_.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app_.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << prog << ": usage: " << e.what() << " (see --help)\n";
    return static_cast<int>(ExitCode::kUsage);
  }

  try {
    check();
  } catch (const Error& e) {
    std::cerr << prog << ": usage: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kUsage);
  }
  if (common_.check_options) return static_cast<int>(ExitCode::kOk);

  StageContext ctx;
  ctx.stage = name_;
  ctx.run_dir = common_.run_dir;
  ctx.quiet = common_.quiet;
  ctx.progress = ParseProgressMode(common_.progress);
  try {
    EnsureWritableDir(ctx.run_dir);
    db::Database database = db::Database::Open(ctx.run_dir / dir_.db_file);
    db::StageRun stage_run(
        database, ctx.run_dir,
        {name_, Version(), JoinCommandLine(argc, argv), OptionsJson(app_).dump()});
    ctx.db = &database;
    ctx.run = &stage_run;
    const TerminationGuard guard(prog, ctx.run_dir, ctx.run_dir / dir_.db_file, stage_run.id());
    try {
      run(ctx);
    } catch (const Error& e) {
      const Error shown = NamingPublishedFile(e);
      stage_run.Fail(shown.what());
      throw shown;
    } catch (const std::exception& e) {
      stage_run.Fail(e.what());
      throw;
    }
    stage_run.Finish();
    return static_cast<int>(ExitCode::kOk);
  } catch (const Error& e) {
    std::cerr << prog << ": error: " << e.what() << "\n";
    return static_cast<int>(e.code());
  } catch (const std::exception& e) {
    std::cerr << prog << ": error: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kFailed);
  }
}

}  // namespace semexp::app
