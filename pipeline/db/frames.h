#pragma once

// The flight's frames in run.db (frames): what explore, simulate and import record, what the
// audit reads camera positions from.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/db/database.h"

namespace semexp::db {

// A position in the world frame, metres.
struct Position {
  double x = 0;
  double y = 0;
  double z = 0;
  bool operator==(const Position&) const = default;
};

// One row of frames: a frame's camera pose T_world_camera and its files.
struct FrameRow {
  std::string timestamp;  // exactly as in rgb.txt
  int iteration = 0;
  Position t;                                // translation
  double qx = 0, qy = 0, qz = 0, qw = 1;     // rotation, unit quaternion
  std::string rgb_file;                      // relative to RUN/flight
  std::string depth_file;                    // relative to RUN/flight
  std::optional<std::string> label_file;     // nullopt: the flight has no labels
  std::optional<std::string> instance_file;  // nullopt: the flight has no instances
  bool operator==(const FrameRow&) const = default;
};

// Replaces every frames row by `frames`, attributed to `stage_run_id`, in one transaction (a
// savepoint inside the caller's).
void ReplaceFrames(Database& db, int64_t stage_run_id, const std::vector<FrameRow>& frames);

// Every frames row, in the order ReplaceFrames wrote them (the flight's).
std::vector<FrameRow> ReadFrames(Database& db);

// The camera position of the frame `timestamp`, or nullopt when run.db has no row for it.
std::optional<Position> FrameCamera(Database& db, const std::string& timestamp);

}  // namespace semexp::db
