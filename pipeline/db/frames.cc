#include "pipeline/db/frames.h"

namespace semexp::db {

void ReplaceFrames(Database& db, int64_t stage_run_id, const std::vector<FrameRow>& frames) {
  Transaction tx(db);
  db.Exec("DELETE FROM frames");
  auto insert = db.Prepare(
      "INSERT INTO frames (timestamp, iteration, tx, ty, tz, qx, qy, qz, qw, rgb_file, depth_file,"
      " label_file, instance_file, stage_run_id) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  for (const FrameRow& f : frames) {
    insert.Run(f.timestamp, f.iteration, f.t.x, f.t.y, f.t.z, f.qx, f.qy, f.qz, f.qw, f.rgb_file,
               f.depth_file, f.label_file, f.instance_file, stage_run_id);
  }
  tx.Commit();
}

std::vector<FrameRow> ReadFrames(Database& db) {
  auto q = db.Prepare(
      "SELECT timestamp, iteration, tx, ty, tz, qx, qy, qz, qw, rgb_file, depth_file, label_file,"
      " instance_file FROM frames ORDER BY rowid");
  std::vector<FrameRow> frames;
  while (q.Step()) {
    FrameRow f;
    f.timestamp = q.Text(0);
    f.iteration = static_cast<int>(q.Int64(1));
    f.t = {q.Double(2), q.Double(3), q.Double(4)};
    f.qx = q.Double(5);
    f.qy = q.Double(6);
    f.qz = q.Double(7);
    f.qw = q.Double(8);
    f.rgb_file = q.Text(9);
    f.depth_file = q.Text(10);
    if (!q.IsNull(11)) f.label_file = q.Text(11);
    if (!q.IsNull(12)) f.instance_file = q.Text(12);
    frames.push_back(std::move(f));
  }
  return frames;
}

std::optional<Position> FrameCamera(Database& db, const std::string& timestamp) {
  auto q = db.Prepare("SELECT tx, ty, tz FROM frames WHERE timestamp = ?");
  q.BindAll(timestamp);
  if (!q.Step()) return std::nullopt;
  return Position{q.Double(0), q.Double(1), q.Double(2)};
}

}  // namespace semexp::db
