#pragma once

// Label flips: how often a voxel's fused class changed over its recorded updates.
//
// A flip is a change of fused_class between two consecutive updates of one voxel in one fuse run
// (voxel_updates rows of equal key and stage_run_id, in id order) where both are labelled:
// becoming labelled (unlabelled → class, i.e. every voxel's first update) is not a flip, nor is
// the reverse (which max and Bayes fusion never record). The report stage calls SummarizeFlips.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/audit/grid.h"
#include "pipeline/db/database.h"
#include "pipeline/db/voxel_updates.h"

namespace semexp::audit {

// Flips of one class (class ids of the run's label set).
struct ClassFlips {
  int64_t from = 0;  // flips away from the class (it was the fused class before)
  int64_t to = 0;    // flips to the class
};

// Totals of the voxels one fusion mode recorded (the fuse run's --fusion).
struct ModeFlips {
  std::string fusion;               // max | bayes | unknown (a stage run without that option)
  std::vector<int64_t> stage_runs;  // fuse stage runs with this mode in voxel_updates, ascending
  int64_t voxels = 0;               // voxels with updates (per fuse run)
  int64_t updates = 0;              // their updates
  int64_t flipped_voxels = 0;       // voxels with at least one flip
  int64_t flips = 0;                // all their flips
};

// Flips over a run's voxel history.
struct FlipSummary {
  std::map<int, ClassFlips> classes;             // by class id; classes with a flip only
  std::map<std::pair<int, int>, int64_t> pairs;  // (from, to) class ids → flips
  std::vector<ModeFlips> modes;                  // by fusion name
  int64_t voxels = 0;                            // the modes' totals
  int64_t updates = 0;
  int64_t flipped_voxels = 0;
  int64_t flips = 0;
};

// One voxel's flips in one fuse run.
struct VoxelFlips {
  VoxelKey key;
  int64_t stage_run_id = 0;
  int64_t updates = 0;
  int64_t flips = 0;
  std::optional<int> first_class;  // fused class after the first / last update
  std::optional<int> last_class;
};

struct FlipQuery {
  std::optional<int> ever_class;  // only voxels fused to this class at some update
  size_t top = 20;                // how many flipped voxels to rank (0 = summary only)
};

struct FlipReport {
  // Voxels with at least one flip, most flips first (ties: more updates, then smaller key).
  std::vector<VoxelFlips> top;
  FlipSummary summary;  // over every voxel the query selects
};

// The whole-table scan ScanFlips streams (voxel_updates of fuse runs that ended `ok`, in key
// order, by the index voxel_updates_by_key without a sort); pipeline/db/voxel_updates.h.
using db::kFlipScanSql;

// One ordered scan with streaming aggregation: memory independent of the number of rows (the
// ranking keeps `top` voxels, the summary fixed class tables).
FlipReport ScanFlips(db::Database& database, const FlipQuery& query);

// Flips per class and per fusion mode over all of run.db's voxel_updates (ScanFlips' summary).
FlipSummary SummarizeFlips(db::Database& database);

}  // namespace semexp::audit
