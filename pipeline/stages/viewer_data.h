#pragma once

// The data of the report's interactive map viewer for one run (schemas/viewer.md): every voxel
// the run's map ever held occupied, the changes of each voxel's state at the end of each
// iteration (from the map-state log, so the viewer rebuilds the map after any iteration), the
// ground truth's classes of each voxel, the flown path, and each voxel's label history (the rows
// semexp-audit voxel prints). Written as two JavaScript files of base64 typed arrays, so a page
// opened from disk (file://, where fetch is refused) loads them with a script tag.

#include <cstdint>
#include <filesystem>
#include <string>

#include "pipeline/core/labels.h"
#include "pipeline/io/flight.h"

namespace semexp::db {
class Database;
}
namespace semexp::world {
struct World;
}

namespace semexp::stages {

struct ViewerDataSizes {
  uint64_t voxels = 0;        // voxels ever occupied
  uint64_t events = 0;        // state changes at iteration ends
  uint64_t history_rows = 0;  // label history rows of those voxels
  uint64_t map_bytes = 0;     // the two files' sizes
  uint64_t history_bytes = 0;
};

// Writes DIR/viewer_map.js and DIR/viewer_history.js for the run in `run_dir` (its map-state
// log, run.db's voxel history, `world` for the ground truth when not null). `id` names the run
// in the files (the report's file-name part).
ViewerDataSizes WriteViewerData(const std::filesystem::path& run_dir, const io::Flight& flight,
                                const LabelSet& labels, const world::World* world,
                                db::Database& database, const std::filesystem::path& dir);

}  // namespace semexp::stages
