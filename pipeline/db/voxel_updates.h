#pragma once

// The voxel history (voxel_updates): one row per voxel a frame updated, with the voxel's state
// after it (semexp-fuse writes it, semexp-audit and the report read it). Reads see only rows of
// fuse runs that ended 'ok': a killed or running fuse's partial rows are not history.

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pipeline/db/database.h"
#include "pipeline/db/frames.h"

namespace semexp::db {

// An OctoMap voxel key (0..65535 per axis).
struct UpdateKey {
  int x = 0;
  int y = 0;
  int z = 0;
  bool operator==(const UpdateKey&) const = default;
};

// One voxel's update by one frame, as fuse records it.
struct VoxelUpdateRow {
  UpdateKey key;
  std::optional<int> observed_class;  // this frame's observation; nullopt: the ray passed through
  std::optional<double> observed_conf;
  std::optional<int> fused_class;  // after fusion; nullopt: unlabelled
  std::optional<double> fused_conf;
  int visits = 0;
  double occupancy = 0;
  bool operator==(const VoxelUpdateRow&) const = default;
};

// Appends one frame's updates, in the order given, attributed to `stage_run_id`, in one
// transaction.
void InsertVoxelUpdates(Database& db, int64_t stage_run_id, const std::string& frame, int iteration,
                        std::span<const VoxelUpdateRow> updates);

// Removes the rows of one fuse run (a failed fuse's partial history).
void DeleteVoxelUpdatesOf(Database& db, int64_t stage_run_id);

// Removes the rows of every fuse run but one (a successful fuse replaces earlier histories).
void DeleteVoxelUpdatesExcept(Database& db, int64_t stage_run_id);

// Whether voxel_updates has any row at all (of any fuse run).
bool HasVoxelUpdates(Database& db);

// One voxel's update as the audit shows it: the row and the frame's camera position.
struct VoxelHistoryRow {
  int64_t id = 0;            // voxel_updates.id (update order = frame order)
  int64_t stage_run_id = 0;  // the fuse run that recorded it
  std::string frame;         // frame timestamp
  int iteration = 0;
  VoxelUpdateRow update;
  std::optional<Position> camera;  // frames' pose; nullopt without a frames row
};

// The query of one voxel's updates, in update order, with each frame's camera position. Binds
// the key as ?1, ?2, ?3 and is answered by the index voxel_updates_by_key (key_x, key_y, key_z),
// whose entries end in the rowid, so ORDER BY id needs no sort; frames by its primary key; the
// run's status by the primary key of stage_runs.
extern const char* const kVoxelHistorySql;

// Every update of `key` (kVoxelHistorySql), in update order; empty when it has none.
std::vector<VoxelHistoryRow> ReadVoxelHistoryRows(Database& db, const UpdateKey& key);

// One update of one voxel, without its frame's camera.
struct KeyUpdateRow {
  std::string frame;
  int iteration = 0;
  std::optional<int> observed_class;
  std::optional<int> fused_class;
  std::optional<double> fused_conf;
  int visits = 0;
};

// The updates of one key after another, one prepared statement for all of them (the audit of an
// object asks for each of its surface voxels): the same rows as kVoxelHistorySql, by the same
// index, without the frames join.
class KeyUpdates {
 public:
  explicit KeyUpdates(Database& db);
  // The updates of `key`, in update order, into `rows` (cleared first).
  void Read(const UpdateKey& key, std::vector<KeyUpdateRow>& rows);

 private:
  Statement query_;
};

// The whole-table scan of fused classes: rows of fuse runs that ended 'ok', in key order, each
// voxel's updates in id order, answered by the index voxel_updates_by_key (its entries end in
// the rowid) without a sort; the run's status by the primary key of stage_runs.
extern const char* const kFlipScanSql;

// One row of kFlipScanSql.
struct FusedClassRow {
  UpdateKey key;
  int64_t stage_run_id = 0;
  std::optional<int64_t> fused_class;  // as stored (not range-checked); nullopt: unlabelled
};

// Streams kFlipScanSql's rows to `row`, one at a time: memory independent of the table's size.
void ScanFusedClasses(Database& db, const std::function<void(const FusedClassRow&)>& row);

// One row of the whole history, as ScanVoxelHistory streams it.
struct HistoryScanRow {
  std::string frame;  // frame timestamp
  int iteration = 0;
  VoxelUpdateRow update;
};

// Streams every update of fuse runs that ended 'ok' to `row`, in key order and, per voxel, in
// update order (the index voxel_updates_by_key, no sort): memory independent of the table's size.
void ScanVoxelHistory(Database& db, const std::function<void(const HistoryScanRow&)>& row);

// Streams every distinct recorded key, in key order (one covering walk of the key index, of all
// rows whatever their fuse run's status), to `key`.
void ScanUpdateKeys(Database& db, const std::function<void(const UpdateKey&)>& key);

}  // namespace semexp::db
