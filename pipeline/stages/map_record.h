#pragma once

// Which stage run made a run's published map (RUN/map) and the options it fused with: the later
// of the last successful semexp-fuse and the last successful semexp-explore --publish-map.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "pipeline/map/integrator.h"
#include "pipeline/stages/fused_map.h"

namespace semexp::db {
class Database;
}

namespace semexp::stages {

struct MapRecord {
  std::string stage;  // "fuse" or "explore"
  int64_t stage_run_id = 0;
  map::IntegratorOptions integrator;  // as recorded and checked
  FusedMapOptions published;          // snapshots and voxel history
};

// nullopt when no stage run published a map. Throws Error naming run.db and the stage run when
// a record does not parse with the stage's options.
std::optional<MapRecord> RecordedMap(db::Database& database, const std::filesystem::path& run_dir);

}  // namespace semexp::stages
