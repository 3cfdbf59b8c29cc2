#pragma once

#include <filesystem>
#include <string>

#include "pipeline/map/integrator.h"
#include "pipeline/stages/fused_map.h"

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
  map::IntegratorOptions integrator;  // occupancy, ranges, fusion (max | bayes) and its parameters
  FusedMapOptions published;  // snapshots and voxel history
  bool keep_clouds = true;  // false: remove RUN/clouds once the map and its log are published
  map::Compat compat = map::Compat::kNone;  // seed-code: carve 3 m, far points ignored

  // Applies `compat` to `integrator`; throws UsageError naming the option.
  void Check();
};

// Adds every fuse option to `cli`: the one mapping between FuseOptions and the command line, the
// --config YAML and the options JSON a run records.
void AddFuseOptions(CLI::App& cli, FuseOptions& options);

// The options of the run's last successful semexp-fuse, parsed strictly (every option recorded,
// nothing unknown) and checked; throws Error naming run.db (and the stage run) when there is none
// or the record does not match the options.
FuseOptions RecordedFuseOptions(db::Database& database, const std::filesystem::path& run_dir);

// Fuses RUN/clouds (frame order of RUN/flight) into RUN/map/{map.ot, map.bt, map_color.ot,
// snapshots/, changes.log}, atomically, recording semantic updates in run.db.
void RunFuse(FuseOptions options, app::StageContext& ctx);

}  // namespace semexp::stages
