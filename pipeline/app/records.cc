#include "pipeline/app/records.h"

#include <Eigen/Geometry>
#include <optional>

namespace semexp::app {

void RecordFrames(db::Database& db, int64_t stage_run_id, const io::Flight& flight) {
  db::Transaction tx(db);
  db.Exec("DELETE FROM frames");
  auto insert = db.Prepare(
      "INSERT INTO frames (timestamp, iteration, tx, ty, tz, qx, qy, qz, qw, rgb_file, depth_file,"
      " label_file, instance_file, stage_run_id) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  for (size_t i = 0; i < flight.frames.size(); ++i) {
    const io::FlightFrame& f = flight.frames[i];
    const Eigen::Vector3d t = f.T_W_C.translation();
    Eigen::Quaterniond q(f.T_W_C.rotation());
    if (q.w() < 0) q.coeffs() *= -1;
    const std::string png = f.timestamp + ".png";
    insert.Run(f.timestamp, f.iteration, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w(),
               "rgb/" + png, "depth/" + png,
               flight.has_labels ? std::optional<std::string>("labels/" + png) : std::nullopt,
               flight.has_instances ? std::optional<std::string>("instances/" + png) : std::nullopt,
               stage_run_id);
  }
  tx.Commit();
}

}  // namespace semexp::app
