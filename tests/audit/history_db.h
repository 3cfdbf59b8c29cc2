#pragma once

// A run.db with hand-written voxel history rows, for the audit library's tests.

#include <optional>
#include <string>

#include "pipeline/audit/grid.h"
#include "pipeline/db/database.h"
#include "tests/support/temp_dir.h"

namespace semexp::audit {

class HistoryDb {
 public:
  HistoryDb() : database_(db::Database::Open(dir_ / "run.db")) {}

  db::Database& db() { return database_; }

  // A stage run of `stage` with options {"fusion": fusion} (an empty fusion: no such option).
  int64_t AddRun(const std::string& fusion, const std::string& stage = "fuse",
                 const std::string& status = "ok") {
    const std::string options = fusion.empty() ? "{}" : R"({"fusion": ")" + fusion + R"("})";
    database_
        .Prepare(
            "INSERT INTO stage_runs (stage, version, command_line, options_json, started_at,"
            " status, pid) VALUES (?, '0', 'x', ?, '2024-01-01T00:00:00.000Z', ?, 1)")
        .Run(stage, options, status);
    return database_.LastInsertRowId();
  }

  // One voxel_updates row; fused nullopt = unlabelled (observed gets the same class).
  void Add(int64_t run, const VoxelKey& key, std::optional<int> fused,
           const std::string& frame = "0", int iteration = 0, double confidence = 0.5,
           int visits = 1) {
    database_
        .Prepare(
            "INSERT INTO voxel_updates (stage_run_id, frame, iteration, key_x, key_y, key_z,"
            " observed_class, observed_conf, fused_class, fused_conf, visits, occupancy)"
            " VALUES (?,?,?,?,?,?,?,?,?,?,?,0.7)")
        .Run(run, frame, iteration, key.x, key.y, key.z, fused, confidence, fused, confidence,
             visits);
  }

  void AddFrame(int64_t run, const std::string& timestamp, int iteration, double x, double y,
                double z) {
    database_
        .Prepare(
            "INSERT INTO frames (timestamp, iteration, tx, ty, tz, qx, qy, qz, qw, rgb_file,"
            " depth_file, stage_run_id) VALUES (?,?,?,?,?,0,0,0,1,'r','d',?)")
        .Run(timestamp, iteration, x, y, z, run);
  }

 private:
  testing::TempDir dir_;
  db::Database database_;
};

}  // namespace semexp::audit
