#pragma once

#include <string>

#include "pipeline/map/integrator.h"

namespace semexp::app {
struct StageContext;
}

namespace semexp::map {

// Options of semexp-fuse (defaults = the paper, DESIGN §5).
struct FuseOptions {
  std::string fusion = "max";    // max | bayes
  IntegratorOptions integrator;  // occupancy, ranges, fusion parameters
  int snapshot_every = 10;  // write map/snapshots/iter_NNNN.ot every N iterations (and the last)
  bool history = true;      // record every semantic voxel update in run.db voxel_updates
  std::string compat =
      "none";  // none | seed-code: the authors' map quirks (carve 3 m, far points ignored)

  // Applies `fusion` and `compat` to `integrator`; throws UsageError naming the option.
  void Check();
};

// Fuses RUN/clouds (frame order of RUN/flight) into RUN/map/{map.ot, map.bt, map_color.ot,
// snapshots/}, atomically, recording semantic updates in run.db.
void Fuse(FuseOptions options, app::StageContext& ctx);

}  // namespace semexp::map
