#include "pipeline/audit/voxel.h"

#include <algorithm>
#include <climits>
#include <cstdint>

namespace semexp::audit {

std::vector<Observation> ReadVoxelHistory(db::Database& database, const VoxelKey& key) {
  std::vector<Observation> history;
  for (db::VoxelHistoryRow& row : db::ReadVoxelHistoryRows(database, {key.x, key.y, key.z})) {
    Observation o;
    o.id = row.id;
    o.stage_run_id = row.stage_run_id;
    o.frame = std::move(row.frame);
    o.iteration = row.iteration;
    o.observed_class = row.update.observed_class;
    o.observed_confidence = row.update.observed_conf.value_or(0);
    o.fused_class = row.update.fused_class;
    o.fused_confidence = row.update.fused_conf.value_or(0);
    o.visits = row.update.visits;
    o.occupancy = row.update.occupancy;
    if (row.camera) o.camera_W = Eigen::Vector3d(row.camera->x, row.camera->y, row.camera->z);
    history.push_back(std::move(o));
  }
  return history;
}

bool HistoryExtent::Contains(const VoxelKey& key) const {
  return key.x >= min.x && key.x <= max.x && key.y >= min.y && key.y <= max.y && key.z >= min.z &&
         key.z <= max.z;
}

HistoryExtent ReadHistoryExtent(db::Database& database, const VoxelKey& near) {
  HistoryExtent extent;
  extent.min = {INT_MAX, INT_MAX, INT_MAX};
  extent.max = {INT_MIN, INT_MIN, INT_MIN};
  int64_t best = INT64_MAX;
  db::ScanUpdateKeys(database, [&](const db::UpdateKey& u) {
    const VoxelKey k{u.x, u.y, u.z};
    extent.min = {std::min(extent.min.x, k.x), std::min(extent.min.y, k.y),
                  std::min(extent.min.z, k.z)};
    extent.max = {std::max(extent.max.x, k.x), std::max(extent.max.y, k.y),
                  std::max(extent.max.z, k.z)};
    const int64_t dx = k.x - near.x;
    const int64_t dy = k.y - near.y;
    const int64_t dz = k.z - near.z;
    const int64_t d2 = dx * dx + dy * dy + dz * dz;
    if (d2 < best) {
      best = d2;
      extent.nearest = k;
    }
  });
  return extent;
}

}  // namespace semexp::audit
