#include "pipeline/db/voxel_updates.h"

namespace semexp::db {

const char* const kVoxelHistorySql =
    "SELECT u.id, u.stage_run_id, u.frame, u.iteration, u.observed_class, u.observed_conf,"
    " u.fused_class, u.fused_conf, u.visits, u.occupancy, f.tx, f.ty, f.tz"
    " FROM voxel_updates AS u LEFT JOIN frames AS f ON f.timestamp = u.frame"
    " WHERE u.key_x = ?1 AND u.key_y = ?2 AND u.key_z = ?3"
    " AND EXISTS (SELECT 1 FROM stage_runs AS s WHERE s.id = u.stage_run_id AND s.status = 'ok')"
    " ORDER BY u.id";

const char* const kFlipScanSql =
    "SELECT key_x, key_y, key_z, stage_run_id, fused_class FROM voxel_updates AS u"
    " WHERE EXISTS (SELECT 1 FROM stage_runs AS s WHERE s.id = u.stage_run_id AND s.status = 'ok')"
    " ORDER BY key_x, key_y, key_z, id";

namespace {

constexpr const char* kKeyUpdatesSql =
    "SELECT frame, iteration, observed_class, fused_class, fused_conf, visits"
    " FROM voxel_updates AS u WHERE key_x = ?1 AND key_y = ?2 AND key_z = ?3"
    " AND EXISTS (SELECT 1 FROM stage_runs AS s WHERE s.id = u.stage_run_id AND s.status = 'ok')"
    " ORDER BY id";

std::optional<int> OptionalInt(const Statement& q, int col) {
  if (q.IsNull(col)) return std::nullopt;
  return static_cast<int>(q.Int64(col));
}

std::optional<double> OptionalDouble(const Statement& q, int col) {
  if (q.IsNull(col)) return std::nullopt;
  return q.Double(col);
}

}  // namespace

void InsertVoxelUpdates(Database& db, int64_t stage_run_id, const std::string& frame, int iteration,
                        std::span<const VoxelUpdateRow> updates) {
  Transaction tx(db);
  auto insert = db.Prepare(
      "INSERT INTO voxel_updates (stage_run_id, frame, iteration, key_x, key_y, key_z,"
      " observed_class, observed_conf, fused_class, fused_conf, visits, occupancy)"
      " VALUES (?,?,?,?,?,?,?,?,?,?,?,?)");
  for (const VoxelUpdateRow& u : updates) {
    insert.Run(stage_run_id, frame, iteration, u.key.x, u.key.y, u.key.z, u.observed_class,
               u.observed_conf, u.fused_class, u.fused_conf, u.visits, u.occupancy);
  }
  tx.Commit();
}

void DeleteVoxelUpdatesOf(Database& db, int64_t stage_run_id) {
  db.Prepare("DELETE FROM voxel_updates WHERE stage_run_id = ?").Run(stage_run_id);
}

void DeleteVoxelUpdatesExcept(Database& db, int64_t stage_run_id) {
  db.Prepare("DELETE FROM voxel_updates WHERE stage_run_id != ?").Run(stage_run_id);
}

bool HasVoxelUpdates(Database& db) {
  auto any = db.Prepare("SELECT EXISTS (SELECT 1 FROM voxel_updates)");
  return any.Step() && any.Int64(0) != 0;
}

std::vector<VoxelHistoryRow> ReadVoxelHistoryRows(Database& db, const UpdateKey& key) {
  auto q = db.Prepare(kVoxelHistorySql);
  q.BindAll(key.x, key.y, key.z);
  std::vector<VoxelHistoryRow> history;
  while (q.Step()) {
    VoxelHistoryRow r;
    r.id = q.Int64(0);
    r.stage_run_id = q.Int64(1);
    r.frame = q.Text(2);
    r.iteration = static_cast<int>(q.Int64(3));
    VoxelUpdateRow& u = r.update;
    u.key = key;
    u.observed_class = OptionalInt(q, 4);
    u.observed_conf = OptionalDouble(q, 5);
    u.fused_class = OptionalInt(q, 6);
    u.fused_conf = OptionalDouble(q, 7);
    u.visits = static_cast<int>(q.Int64(8));
    u.occupancy = q.Double(9);
    if (!q.IsNull(10)) r.camera = Position{q.Double(10), q.Double(11), q.Double(12)};
    history.push_back(std::move(r));
  }
  return history;
}

KeyUpdates::KeyUpdates(Database& db) : query_(db.Prepare(kKeyUpdatesSql)) {}

void KeyUpdates::Read(const UpdateKey& key, std::vector<KeyUpdateRow>& rows) {
  rows.clear();
  query_.Reset();
  query_.BindAll(key.x, key.y, key.z);
  while (query_.Step()) {
    KeyUpdateRow r;
    r.frame = query_.Text(0);
    r.iteration = static_cast<int>(query_.Int64(1));
    r.observed_class = OptionalInt(query_, 2);
    r.fused_class = OptionalInt(query_, 3);
    r.fused_conf = OptionalDouble(query_, 4);
    r.visits = static_cast<int>(query_.Int64(5));
    rows.push_back(std::move(r));
  }
}

void ScanFusedClasses(Database& db, const std::function<void(const FusedClassRow&)>& row) {
  auto q = db.Prepare(kFlipScanSql);
  FusedClassRow r;
  while (q.Step()) {
    r.key = {static_cast<int>(q.Int64(0)), static_cast<int>(q.Int64(1)),
             static_cast<int>(q.Int64(2))};
    r.stage_run_id = q.Int64(3);
    r.fused_class = q.IsNull(4) ? std::nullopt : std::optional<int64_t>(q.Int64(4));
    row(r);
  }
}

void ScanVoxelHistory(Database& db, const std::function<void(const HistoryScanRow&)>& row) {
  auto q = db.Prepare(
      "SELECT key_x, key_y, key_z, frame, iteration, observed_class, observed_conf, fused_class,"
      " fused_conf, visits, occupancy FROM voxel_updates AS u"
      " WHERE EXISTS (SELECT 1 FROM stage_runs AS s WHERE s.id = u.stage_run_id AND s.status = 'ok')"
      " ORDER BY key_x, key_y, key_z, id");
  HistoryScanRow r;
  while (q.Step()) {
    r.update.key = {static_cast<int>(q.Int64(0)), static_cast<int>(q.Int64(1)),
                    static_cast<int>(q.Int64(2))};
    r.frame = q.Text(3);
    r.iteration = static_cast<int>(q.Int64(4));
    r.update.observed_class = OptionalInt(q, 5);
    r.update.observed_conf = OptionalDouble(q, 6);
    r.update.fused_class = OptionalInt(q, 7);
    r.update.fused_conf = OptionalDouble(q, 8);
    r.update.visits = static_cast<int>(q.Int64(9));
    r.update.occupancy = q.Double(10);
    row(r);
  }
}

void ScanUpdateKeys(Database& db, const std::function<void(const UpdateKey&)>& key) {
  // The index holds the keys in order: a covering scan that skips repeated keys cheaply.
  auto q =
      db.Prepare("SELECT key_x, key_y, key_z FROM voxel_updates INDEXED BY voxel_updates_by_key");
  std::optional<UpdateKey> last;
  while (q.Step()) {
    const UpdateKey k{static_cast<int>(q.Int64(0)), static_cast<int>(q.Int64(1)),
                      static_cast<int>(q.Int64(2))};
    if (last && k == *last) continue;
    last = k;
    key(k);
  }
}

}  // namespace semexp::db
