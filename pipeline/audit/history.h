#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "pipeline/audit/grid.h"
#include "pipeline/core/labels.h"
#include "pipeline/db/database.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/run_layout.h"

namespace semexp::audit {

namespace fs = std::filesystem;

// The fusion mode (the recorded --fusion) of every semexp-fuse and semexp-explore stage run in
// run.db, by stage_runs.id: what voxel_updates.stage_run_id points to.
std::map<int64_t, std::string> FuseModes(db::Database& database);

// The voxel history of a run as the audit reads it: RUN/run.db's voxel_updates (what the stage run
// that published the map recorded: semexp-fuse, or semexp-explore --publish-map), the grid it was
// fused on (its recorded --resolution), the
// label set and the flight (for class names and, where run.db has no frames rows, poses).
class RunHistory {
 public:
  // Throws Error naming run.db and what to run when the run has no voxel history: never fused,
  // fused with --history false, or fused clouds without labels.
  static RunHistory Open(db::Database& database, const fs::path& run_dir);

  db::Database& db() const { return *db_; }
  const fs::path& run_dir() const { return run_dir_; }
  std::string db_file() const { return io::RunLayout(run_dir_).db().string(); }
  const MapGrid& grid() const { return grid_; }
  const LabelSet& labels() const { return labels_; }
  const io::Flight& flight() const { return flight_; }
  // Fusion mode of a fuse stage run; "unknown" for a run that is not one.
  std::string FusionOf(int64_t stage_run_id) const;

  // The class's name; "" for none (NULL), the id's digits when outside the label set.
  std::string ClassName(std::optional<int> id) const;
  // The id of class `name`; throws UsageError(option, ...) listing the closest valid names.
  int ClassId(const std::string& name, const std::string& option) const;
  // T_W_C's translation of a frame from RUN/flight (the fallback when run.db has no frames row,
  // e.g. an imported or hand-written flight); nullopt when the flight does not list it.
  std::optional<Eigen::Vector3d> FlightCamera(const std::string& timestamp) const;
  // The camera position of a frame: run.db frames, else FlightCamera.
  std::optional<Eigen::Vector3d> Camera(const std::string& timestamp) const;
  // The frame's index in the flight (frame order), or the flight's size when it is not listed.
  size_t FrameIndex(const std::string& timestamp) const;

 private:
  RunHistory(db::Database& database, fs::path run_dir, double resolution, LabelSet labels,
             io::Flight flight);

  db::Database* db_;
  fs::path run_dir_;
  MapGrid grid_;
  LabelSet labels_;
  io::Flight flight_;
  std::map<int64_t, std::string> fuse_modes_;
  std::map<std::string, size_t> frame_index_;  // flight frame by timestamp
};

}  // namespace semexp::audit
