#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/audit/grid.h"
#include "pipeline/db/database.h"
#include "pipeline/db/voxel_updates.h"

namespace semexp::audit {

// One voxel_updates row of one voxel: the frame's observation and the voxel's state after it.
struct Observation {
  int64_t id = 0;            // voxel_updates.id (update order = frame order)
  int64_t stage_run_id = 0;  // the fuse run that recorded it
  std::string frame;         // frame timestamp
  int iteration = 0;
  std::optional<Eigen::Vector3d> camera_W;  // run.db frames pose; nullopt without a frames row
  std::optional<int> observed_class;        // class id; nullopt = none
  double observed_confidence = 0;
  std::optional<int> fused_class;  // after fusion; nullopt = unlabelled
  double fused_confidence = 0;
  int visits = 0;
  double occupancy = 0;
};

// The query ReadVoxelHistory runs: one voxel's updates of fuse runs that ended `ok`, in update
// order, with each frame's camera position, by the index voxel_updates_by_key without a sort;
// pipeline/db/voxel_updates.h.
using db::kVoxelHistorySql;

// Every recorded update of `key`, in update order (empty when it has none).
std::vector<Observation> ReadVoxelHistory(db::Database& database, const VoxelKey& key);

// Where the recorded voxels are: the box of their keys, and the one nearest to a key (for a
// "no update here" message). One pass over the key index, so only for error paths.
struct HistoryExtent {
  VoxelKey min;                     // smallest key per axis
  VoxelKey max;                     // largest key per axis
  std::optional<VoxelKey> nearest;  // nearest recorded voxel (Euclidean in keys); none if empty
  bool Contains(const VoxelKey& key) const;
};
HistoryExtent ReadHistoryExtent(db::Database& database, const VoxelKey& near);

}  // namespace semexp::audit
