#include "pipeline/audit/voxel.h"

#include <algorithm>
#include <climits>
#include <cstdint>

namespace semexp::audit {

const char* const kVoxelHistorySql =
    "SELECT u.id, u.stage_run_id, u.frame, u.iteration, u.observed_class, u.observed_conf,"
    " u.fused_class, u.fused_conf, u.visits, u.occupancy, f.tx, f.ty, f.tz"
    " FROM voxel_updates AS u LEFT JOIN frames AS f ON f.timestamp = u.frame"
    " WHERE u.key_x = ?1 AND u.key_y = ?2 AND u.key_z = ?3"
    " AND EXISTS (SELECT 1 FROM stage_runs AS s WHERE s.id = u.stage_run_id AND s.status = 'ok')"
    " ORDER BY u.id";

namespace {

std::optional<int> OptionalInt(const db::Statement& q, int col) {
  if (q.IsNull(col)) return std::nullopt;
  return static_cast<int>(q.Int64(col));
}

double OptionalDouble(const db::Statement& q, int col) { return q.IsNull(col) ? 0 : q.Double(col); }

}  // namespace

std::vector<Observation> ReadVoxelHistory(db::Database& database, const VoxelKey& key) {
  auto q = database.Prepare(kVoxelHistorySql);
  q.BindAll(key.x, key.y, key.z);
  std::vector<Observation> history;
  while (q.Step()) {
    Observation o;
    o.id = q.Int64(0);
    o.stage_run_id = q.Int64(1);
    o.frame = q.Text(2);
    o.iteration = static_cast<int>(q.Int64(3));
    o.observed_class = OptionalInt(q, 4);
    o.observed_confidence = OptionalDouble(q, 5);
    o.fused_class = OptionalInt(q, 6);
    o.fused_confidence = OptionalDouble(q, 7);
    o.visits = static_cast<int>(q.Int64(8));
    o.occupancy = q.Double(9);
    if (!q.IsNull(10)) o.camera_W = Eigen::Vector3d(q.Double(10), q.Double(11), q.Double(12));
    history.push_back(std::move(o));
  }
  return history;
}

bool HistoryExtent::Contains(const VoxelKey& key) const {
  return key.x >= min.x && key.x <= max.x && key.y >= min.y && key.y <= max.y && key.z >= min.z &&
         key.z <= max.z;
}

HistoryExtent ReadHistoryExtent(db::Database& database, const VoxelKey& near) {
  // The index holds the keys in order: a covering scan that skips repeated keys cheaply.
  auto q = database.Prepare(
      "SELECT key_x, key_y, key_z FROM voxel_updates INDEXED BY voxel_updates_by_key");
  HistoryExtent extent;
  extent.min = {INT_MAX, INT_MAX, INT_MAX};
  extent.max = {INT_MIN, INT_MIN, INT_MIN};
  int64_t best = INT64_MAX;
  VoxelKey last{-1, -1, -1};
  while (q.Step()) {
    const VoxelKey k{static_cast<int>(q.Int64(0)), static_cast<int>(q.Int64(1)),
                     static_cast<int>(q.Int64(2))};
    if (k == last) continue;
    last = k;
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
  }
  return extent;
}

}  // namespace semexp::audit
