#pragma once

// Everything a fused map publishes under RUN/map (docs/architecture.md, "The run directory"): the
// map-state log, the snapshots, the voxel history in run.db and the final maps. semexp-fuse fills
// it from the annotated clouds; semexp-explore --publish-map from its loop, frame by frame as it
// flies, so a simulated flight needs no second pass through segment, annotate and fuse.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "pipeline/core/fs.h"
#include "pipeline/core/labels.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/map_log.h"
#include "pipeline/io/run_layout.h"
#include "pipeline/map/integrator.h"
#include "pipeline/map/semantic_octree.h"

namespace semexp::app {
struct StageContext;
}

namespace semexp::stages {

// What a fused map publishes besides the map itself.
struct FusedMapOptions {
  int snapshot_every = 10;  // map/snapshots/iter_NNNN.ot every N iterations (and the last)
  bool history = true;      // every semantic voxel update in run.db voxel_updates
};

// Integrates frames into `tree` and stages RUN/map/ as they come; Commit publishes it. Until then
// the previous map/ and voxel history stay as they were (a failed stage's rows are removed).
class FusedMapPublisher {
 public:
  FusedMapPublisher(map::SemanticOcTree& tree, const map::IntegratorOptions& integrator,
                    const FusedMapOptions& options, app::StageContext& ctx);
  ~FusedMapPublisher();
  FusedMapPublisher(const FusedMapPublisher&) = delete;
  FusedMapPublisher& operator=(const FusedMapPublisher&) = delete;

  // Integrates flight frame `index` (snapshots the iteration before it when `frame` starts a new
  // one), logs its changes and records its history; returns the changes (valid until the next
  // call). An error in the cloud names `cloud_file` when given (the file it was read from);
  // write errors name the output.
  const std::vector<map::NodeChange>& Fuse(map::Integrator& integrator,
                                           const cloud::AnnotatedCloud& cloud, uint32_t index,
                                           const io::FlightFrame& frame,
                                           const std::optional<fs::path>& cloud_file = {});

  // Writes the last snapshot and map.ot, map.bt, map_color.ot, copies `explore_final` (when given
  // and present: explore's loop map, which a fuse keeps) and replaces RUN/map; the voxel history
  // becomes this stage run's alone.
  void Commit(const LabelSet& labels, const std::optional<fs::path>& explore_final);

  uint32_t frames() const { return log_.frames(); }
  // RUN/map/ as staged: a stage may add files of its own before Commit.
  const io::MapLayout& staged() const { return staged_; }

 private:
  void Snapshot(int iteration);

  map::SemanticOcTree& tree_;
  FusedMapOptions options_;
  app::StageContext& ctx_;
  StagingDir staging_;
  io::MapLayout staged_;  // the layout inside the staging directory
  io::MapLogWriter log_;
  std::vector<map::VoxelUpdate> updates_;
  std::vector<map::NodeChange> changes_;
  std::optional<int> iteration_;  // the last frame's iteration
  bool committed_ = false;
};

}  // namespace semexp::stages
