#include "pipeline/app/record_frames.h"

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "pipeline/db/frames.h"

namespace semexp::app {

void RecordFrames(db::Database& db, int64_t stage_run_id, const io::Flight& flight) {
  std::vector<db::FrameRow> rows;
  rows.reserve(flight.frames.size());
  for (const io::FlightFrame& f : flight.frames) {
    const Eigen::Vector3d t = f.T_W_C.translation();
    Eigen::Quaterniond q(f.T_W_C.rotation());
    if (q.w() < 0) q.coeffs() *= -1;
    const std::string png = f.timestamp + ".png";
    db::FrameRow row;
    row.timestamp = f.timestamp;
    row.iteration = f.iteration;
    row.t = {t.x(), t.y(), t.z()};
    row.qx = q.x();
    row.qy = q.y();
    row.qz = q.z();
    row.qw = q.w();
    row.rgb_file = "rgb/" + png;
    row.depth_file = "depth/" + png;
    if (flight.has_labels) row.label_file = "labels/" + png;
    if (flight.has_instances) row.instance_file = "instances/" + png;
    rows.push_back(std::move(row));
  }
  db::ReplaceFrames(db, stage_run_id, rows);
}

}  // namespace semexp::app
