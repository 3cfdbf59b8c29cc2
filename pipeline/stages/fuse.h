#pragma once

#include <filesystem>
#include <string>

#include "pipeline/map/integrator.h"

namespace semexp::db {
class Database;
}
namespace CLI {
class App;
}
namespace semexp::app {
struct StageContext;
}

namespace semexp::stages {

// Options of semexp-fuse (defaults = the paper; schemas/options.md).
struct FuseOptions {
  std::string fusion = "max";    // max | bayes
  map::IntegratorOptions integrator;  // occupancy, ranges, fusion parameters
  int snapshot_every = 10;  // write map/snapshots/iter_NNNN.ot every N iterations (and the last)
  bool history = true;      // record every semantic voxel update in run.db voxel_updates
  bool keep_clouds = true;  // false: remove RUN/clouds once the map and its log are published
  std::string compat =
      "none";  // none | seed-code: the authors' map quirks (carve 3 m, far points ignored)

  // Applies `fusion` and `compat` to `integrator`; throws UsageError naming the option.
  void Check();
};

// Adds every fuse option to `cli` (shared by semexp-fuse and semexp-metrics, which re-fuses with
// the options the run's fuse recorded).
void AddFuseOptions(CLI::App& cli, FuseOptions& options);

// The options of the run's last successful semexp-fuse, checked; throws Error naming run.db and
// what to run first when there is none.
FuseOptions RecordedFuseOptions(db::Database& database, const std::filesystem::path& run_dir);

// Fuses RUN/clouds (frame order of RUN/flight) into RUN/map/{map.ot, map.bt, map_color.ot,
// snapshots/, changes.log}, atomically, recording semantic updates in run.db.
void RunFuse(FuseOptions options, app::StageContext& ctx);

}  // namespace semexp::stages
